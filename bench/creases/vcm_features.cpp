// vcm_features: CGAL's Voronoi Covariance Measure sharp-feature detector (Merigot, Ovsjanikov,
// Guibas 2011; CGAL/vcm_estimate_edges.h), run on an XYZ cloud for the crease benchmark
// (bench/creases/). Benchmark-only: not part of the CMake build; scripts/crease_bench.sh
// compiles it against Debian's header-only CGAL 5.5.
//
//   vcm_features IN.xyz OUT.xyz [--R-spacings 4] [--r-spacings 4] [--threshold 0.28]
//                               [--R ABS] [--r ABS] [--ratios ALL.xyz]
//
// The radii are given in units of the cloud's median nearest-neighbour spacing (measured here,
// so the program is scale-free like the benchmark's tolerances); --R / --r set absolute values.
// OUT.xyz gets the flagged points (%.9g); --ratios writes every point with its VCM ratio
// lambda_2 / (lambda_1 + lambda_2 + lambda_3) as a 4th column (for choosing the threshold
// without rerunning). One JSON line on stdout gives the parameters used,
// the counts and the timings.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/vcm_estimate_edges.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool read_xyz(const char* path, std::vector<Point>& points) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    double x, y, z;
    if (!(s >> x >> y >> z)) {
      std::fprintf(stderr, "vcm_features: %s: bad line: %s\n", path, line.c_str());
      return false;
    }
    points.emplace_back(x, y, z);
  }
  return true;
}

// Median distance to the nearest other point (the benchmark's spacing, as scipy computes it).
double median_spacing(const std::vector<Point>& points) {
  using Traits = CGAL::Search_traits_3<Kernel>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
  Search::Tree tree(points.begin(), points.end());
  std::vector<double> d;
  d.reserve(points.size());
  for (const Point& p : points) {
    Search search(tree, p, 2);  // the point itself and its nearest neighbour
    double best = 0;
    for (auto it = search.begin(); it != search.end(); ++it) best = std::max(best, std::sqrt(it->second));
    d.push_back(best);
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: vcm_features IN.xyz OUT.xyz [--R-spacings 4] [--r-spacings 4] [--threshold 0.28] "
               "[--R ABS] [--r ABS] [--ratios ALL.xyz]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) usage();
  // Defaults: the best mean F1 of a grid (R 2-10, r 2-6 spacings, threshold 0.1-0.45) on joint
  // and spool, 50k points, all three noise levels (docs/crease_benchmark.md). CGAL's example
  // values (R 0.15, r 0.1 on a unit shape: about 20 and 13 spacings here) flag bands far wider
  // than the benchmark's tolerances.
  double R_spacings = 4, r_spacings = 4, threshold = 0.28, R_abs = 0, r_abs = 0;
  const char* ratios_path = nullptr;
  for (int i = 3; i < argc; ++i) {
    if (i + 1 >= argc) usage();
    const double value = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--ratios")) ratios_path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--R-spacings")) R_spacings = value;
    else if (!std::strcmp(argv[i], "--r-spacings")) r_spacings = value;
    else if (!std::strcmp(argv[i], "--threshold")) threshold = value;
    else if (!std::strcmp(argv[i], "--R")) R_abs = value;
    else if (!std::strcmp(argv[i], "--r")) r_abs = value;
    else usage();
    ++i;
  }
  std::vector<Point> points;
  auto t0 = std::chrono::steady_clock::now();
  if (!read_xyz(argv[1], points) || points.size() < 4) {
    std::fprintf(stderr, "vcm_features: cannot read at least 4 points from %s\n", argv[1]);
    return 2;
  }
  const double read_seconds = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const double spacing = median_spacing(points);
  const double R = R_abs > 0 ? R_abs : R_spacings * spacing;
  const double r = r_abs > 0 ? r_abs : r_spacings * spacing;
  const double spacing_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  std::vector<std::array<double, 6>> cov;
  CGAL::compute_vcm(points, cov, R, r);
  const double vcm_seconds = seconds_since(t0);

  std::FILE* out = std::fopen(argv[2], "w");
  if (!out) {
    std::fprintf(stderr, "vcm_features: cannot write %s\n", argv[2]);
    return 2;
  }
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!CGAL::vcm_is_on_feature_edge(cov[i], threshold)) continue;
    std::fprintf(out, "%.9g %.9g %.9g\n", points[i].x(), points[i].y(), points[i].z());
    ++flagged;
  }
  if (std::fclose(out) != 0) {
    std::fprintf(stderr, "vcm_features: cannot write %s\n", argv[2]);
    return 2;
  }
  if (ratios_path) {
    std::FILE* all = std::fopen(ratios_path, "w");
    if (!all) {
      std::fprintf(stderr, "vcm_features: cannot write %s\n", ratios_path);
      return 2;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      // The ratio vcm_is_on_feature_edge compares with the threshold (eigenvalues ascending).
      std::array<double, 3> ev{0, 0, 0};
      double ratio = 0;
      if (CGAL::Default_diagonalize_traits<double, 3>::diagonalize_selfadjoint_covariance_matrix(cov[i], ev))
        ratio = ev[1] / (ev[0] + ev[1] + ev[2]);
      std::fprintf(all, "%.9g %.9g %.9g %.6g\n", points[i].x(), points[i].y(), points[i].z(), ratio);
    }
    std::fclose(all);
  }
  std::printf(
      "{\"points\": %zu, \"spacing\": %.9g, \"R\": %.9g, \"r\": %.9g, \"R_spacings\": %.6g, \"r_spacings\": %.6g, "
      "\"threshold\": %.6g, \"flagged\": %zu, \"read_seconds\": %.3f, \"spacing_seconds\": %.3f, "
      "\"vcm_seconds\": %.3f}\n",
      points.size(), spacing, R, r, R / spacing, r / spacing, threshold, flagged, read_seconds, spacing_seconds,
      vcm_seconds);
  return 0;
}
