// Per-point estimation (method.md B.1-B.4, docs/curvature.md) stage by stage on the synthetic stone
// tool (sample::sample_stone_tool, noise-free, in index_cloud's spatial order) at 100k, 650k (the
// paper's largest cloud) and 1M points: wall seconds per stage and the peak resident memory of
// the pipeline. A plain program printing a table; each size runs in a child process so that its
// peak RSS is its own.
//
//   curvature_bench [--sizes 100000,650000,1000000] [--threads T] [--repeat R] [--cloud stone|ellipsoid]
//
// --cloud ellipsoid takes knn_bench's bumpy ellipsoid (bench_clouds.h) instead, to compare with
// the k-NN figures of docs/benchmarks.md on the same points.
//
// Columns (estimate_curvature's StageSeconds, default options): knn = find_neighbours (M = 30),
// pca = PCA normals, select = angle criterion, smooth = 5 Gaussian iterations, renorm =
// refine_normals on the smoothed cloud, orient = propagation + flips (serial), fit = cubic fit;
// curv = knn + pca + select + renorm + fit, all = every stage;
// kept = kept neighbours per point. Best of R runs (default 3) per column. peakMiB is VmHWM of the child after the pipeline runs (sampling and
// indexing included), pipeMiB that minus the RSS of the indexed cloud before them (VmHWM is reset
// after indexing where the kernel allows).
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/sample/stone_tool.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bench_clouds.h"

using namespace cloudcurves;

namespace {

// VmHWM and VmRSS of this process in MiB.
double status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, len, key) == 0) return std::atof(line.c_str() + len + 1) / 1024.0;
  return 0;
}

bool reset_peak() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

void run_size(std::size_t n, int repeat, bool ellipsoid) {
  sample::SampleOptions so;
  so.points = n;
  so.seed = 1;
  Cloud cloud = ellipsoid ? bench::surface_cloud(n, /*shuffled=*/true) : sample::sample_stone_tool(sample::make_stone_tool(1), so);
  cloud.fields.clear();  // the "primitive" ground-truth field is not part of the pipeline
  cloud.fields.shrink_to_fit();
  const KdTree tree = index_cloud(cloud);
  const double base_rss = status_mib("VmRSS:");
  const bool reset = reset_peak();

  StageSeconds best;
  best.neighbours = best.normals = best.selection = best.smoothing = best.renormals = best.orientation = best.fit = 1e30;
  double best_curv = 1e30, best_all = 1e30;
  double kept = 0;
  for (int r = 0; r < repeat; ++r) {
    const CurvatureField field = estimate_curvature(cloud, tree);
    const StageSeconds& s = field.seconds;
    best.neighbours = std::min(best.neighbours, s.neighbours);
    best.normals = std::min(best.normals, s.normals);
    best.selection = std::min(best.selection, s.selection);
    best.smoothing = std::min(best.smoothing, s.smoothing);
    best.renormals = std::min(best.renormals, s.renormals);
    best.orientation = std::min(best.orientation, s.orientation);
    best.fit = std::min(best.fit, s.fit);
    best_curv = std::min(best_curv, s.curvature());
    best_all = std::min(best_all, s.total());
    kept = static_cast<double>(field.kept.indices.size()) / static_cast<double>(n);
  }
  const double peak = status_mib("VmHWM:");
  std::printf("%8zu %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f | %6.3f %6.3f | %5.2f %7.0f %7.0f%s\n", n, best.neighbours,
              best.normals, best.selection, best.smoothing, best.renormals, best.orientation, best.fit, best_curv, best_all,
              kept, peak, peak - base_rss, reset ? "" : " (peak not reset)");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes = {100000, 650000, 1000000};
  int threads = 0, repeat = 3;
  bool ellipsoid = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--sizes" && a + 1 < argc) {
      sizes.clear();
      std::string list = argv[++a];
      for (std::size_t p = 0; p < list.size();) {
        const std::size_t q = std::min(list.find(',', p), list.size());
        sizes.push_back(std::stoull(list.substr(p, q - p)));
        p = q + 1;
      }
    } else if (arg == "--threads" && a + 1 < argc) {
      threads = std::atoi(argv[++a]);
    } else if (arg == "--repeat" && a + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--cloud" && a + 1 < argc && (std::strcmp(argv[a + 1], "stone") == 0 || std::strcmp(argv[a + 1], "ellipsoid") == 0)) {
      ellipsoid = std::strcmp(argv[++a], "ellipsoid") == 0;
    } else {
      std::fprintf(stderr, "usage: curvature_bench [--sizes N,N,...] [--threads T] [--repeat R] [--cloud stone|ellipsoid]\n");
      return 2;
    }
  }
  set_thread_count(threads);
  std::printf("%s, threads %d, best of %d\n", ellipsoid ? "bumpy ellipsoid" : "stone tool", thread_count(), repeat);
  std::printf("%8s %6s %6s %6s %6s %6s %6s %6s | %6s %6s | %5s %7s %7s\n", "points", "knn", "pca", "select", "smooth",
              "renorm", "orient", "fit", "curv", "all", "kept", "peakMiB", "pipeMiB");
  for (std::size_t n : sizes) {
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
      run_size(n, repeat, ellipsoid);
      std::_Exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("%8zu failed\n", n);
  }
  return 0;
}
