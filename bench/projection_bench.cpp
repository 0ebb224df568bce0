// PointProjection (method.md A.3) timings and accuracy on the paper's B-spline test patch: per
// projection, reference vs fast path, paper vs robust, for N = 10k .. 5M; agreement of the fast
// path with the reference; accuracy against the exact (Newton) intersection on thin and thick
// clouds (the paper's Tables 1 and 2). A plain program printing tables (docs/projection.md quotes
// them).
//
//   projection_bench [--quick] [--sizes 10000,100000,...] [--rays R]
//
// Times are per projection, single thread, as thread CPU time (the wall time on a shared machine
// is larger by whatever else runs) and, for the batch, wall time over all threads.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/project/projection.h>
#include <cloudcurves/sample/bspline_patch.h>
#include <cloudcurves/sample/random.h>

#include "projection_support.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

using namespace cloudcurves;

namespace {


double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Vertices near the patch (0.5-20 mm off, tilted up to ~30 degrees: the paper's setting and the
// polyline case) or far (200-1000 mm, tilted up to ~50 degrees: camera clicks).
std::vector<Ray> make_rays(int count, bool far, std::uint64_t seed) {
  const auto& patch = sample::paper_test_surface();
  sample::Rng rng(seed);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const double u = rng.uniform(0.1, 0.9), v = rng.uniform(0.1, 0.9);
    const Vec3d dir = -(patch.normal(u, v) + (far ? 0.8 : 0.5) * sample::uniform_unit_vector(rng)).normalized();
    const double distance = far ? rng.uniform(200, 1000) : rng.uniform(0.5, 20);
    rays.push_back({patch.point(u, v) - distance * dir, dir});
  }
  return rays;
}

// Vertices along a curve across the patch (v = 0.5, u = 0.1 .. 0.9), 5 mm off along the normal:
// consecutive projections touch the same memory, as when a polyline is projected.
std::vector<Ray> curve_rays(int count) {
  const auto& patch = sample::paper_test_surface();
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const double u = 0.1 + 0.8 * i / std::max(1, count - 1);
    const Vec3d normal = patch.normal(u, 0.5);
    rays.push_back({patch.point(u, 0.5) + 5 * normal, -normal});
  }
  return rays;
}



template <class F>
double cpu_per_call(const std::vector<Ray>& rays, F f) {
  const double t0 = bench::cpu_seconds();
  for (const Ray& r : rays) f(r);
  return (bench::cpu_seconds() - t0) / static_cast<double>(rays.size());
}

struct Accuracy {
  double mean = 0, median = 0, p95 = 0, max = 0, iterations = 0, subcloud = 0;
  int misses = 0, caps = 0, rays = 0;
};

Accuracy accuracy(const ProjectionContext& context, const std::vector<Ray>& rays, const ProjectionOptions& options) {
  const auto& patch = sample::paper_test_surface();
  std::vector<double> errors;
  Accuracy a;
  for (const Ray& ray : rays) {
    const auto hit = patch.intersect_line(ray.origin, ray.direction);
    if (!hit) continue;
    ++a.rays;
    const ProjectionResult r = project_point(context, ray, options);
    a.iterations += r.iterations;
    a.subcloud += static_cast<double>(r.subcloud_size);
    if (r.status == ProjectionStatus::miss) {
      ++a.misses;
      continue;
    }
    if (r.status == ProjectionStatus::iteration_cap) ++a.caps;
    errors.push_back((r.point - hit->point).norm());
  }
  a.iterations /= std::max(1, a.rays);
  a.subcloud /= std::max(1, a.rays);
  if (errors.empty()) return a;
  std::sort(errors.begin(), errors.end());
  for (double e : errors) a.mean += e;
  a.mean /= static_cast<double>(errors.size());
  a.median = errors[errors.size() / 2];
  a.p95 = errors[errors.size() * 95 / 100];
  a.max = errors.back();
  return a;
}

void timing_table(const std::vector<std::size_t>& sizes, int rays) {
  std::printf("\n## Time per projection (thread CPU time, ms), paper's patch, %d rays\n\n", rays);
  std::printf("| N | spacing mm | context s | ref paper near | fast paper near | fast paper curve | fast paper far | "
              "ref robust near | fast robust near | fast robust curve | fast robust far | batch robust near, %d threads "
              "(wall) |\n",
              thread_count());
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<Ray> near = make_rays(rays, false, 1), far = make_rays(rays, true, 2), curve = curve_rays(rays);
  for (std::size_t n : sizes) {
    const Cloud cloud = bench::patch_cloud(n, 0);
    const double w0 = wall_seconds();
    const ProjectionContext context(cloud);
    const double build = wall_seconds() - w0;
    const ProjectionOptions paper = bench::method_options(ProjectionMethod::paper), robust = bench::method_options(ProjectionMethod::robust);
    // The reference is O(N) per iteration: fewer rays for big clouds.
    const std::vector<Ray> ref_rays(near.begin(), near.begin() + std::max<std::size_t>(3, std::min<std::size_t>(near.size(), 2000000 / n)));
    const double ref_paper = cpu_per_call(ref_rays, [&](const Ray& r) { project_point_reference(context, r, paper); });
    const double ref_robust = cpu_per_call(ref_rays, [&](const Ray& r) { project_point_reference(context, r, robust); });
    const double fast_near = cpu_per_call(near, [&](const Ray& r) { project_point(context, r, paper); });
    const double fast_curve = cpu_per_call(curve, [&](const Ray& r) { project_point(context, r, paper); });
    const double fast_far = cpu_per_call(far, [&](const Ray& r) { project_point(context, r, paper); });
    const double robust_near = cpu_per_call(near, [&](const Ray& r) { project_point(context, r, robust); });
    const double robust_curve = cpu_per_call(curve, [&](const Ray& r) { project_point(context, r, robust); });
    const double robust_far = cpu_per_call(far, [&](const Ray& r) { project_point(context, r, robust); });
    const double b0 = wall_seconds();
    const auto batch = project_points(context, near, robust);
    if (batch.size() != near.size()) std::abort();
    const double batch_wall = (wall_seconds() - b0) / static_cast<double>(near.size());
    std::printf("| %zu | %.3f | %.2f | %.3f | %.4f | %.4f | %.4f | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n,
                context.spacing(), build, 1e3 * ref_paper, 1e3 * fast_near, 1e3 * fast_curve, 1e3 * fast_far,
                1e3 * ref_robust, 1e3 * robust_near, 1e3 * robust_curve, 1e3 * robust_far, 1e3 * batch_wall);
    std::fflush(stdout);
  }
}

void agreement_table(const std::vector<std::size_t>& sizes, int rays) {
  std::printf("\n## Fast path vs reference: rays whose results differ by more than 1e-6 x diagonal\n\n");
  std::printf("| N | noise r mm | rays near + far | paper differ | robust differ | max difference mm (agreeing rays) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (std::size_t n : sizes) {
    for (double noise : {0.0, 2.0}) {
      const Cloud cloud = bench::patch_cloud(n, noise);
      const ProjectionContext context(cloud);
      const double tol = 1e-6 * bounding_box(cloud).diagonal();
      std::vector<Ray> all = make_rays(rays, false, 3), far = make_rays(rays, true, 4);
      all.insert(all.end(), far.begin(), far.end());
      int differ[2] = {0, 0};
      double max_diff = 0;
      for (int m = 0; m < 2; ++m) {
        const ProjectionOptions o = bench::method_options(m == 0 ? ProjectionMethod::paper : ProjectionMethod::robust);
        for (const Ray& r : all) {
          const ProjectionResult f = project_point(context, r, o), g = project_point_reference(context, r, o);
          const bool both_miss = f.status == ProjectionStatus::miss && g.status == ProjectionStatus::miss;
          const double d = both_miss ? 0 : (f.point - g.point).norm();
          if (f.status != g.status || !(d <= tol)) {
            ++differ[m];
          } else {
            max_diff = std::max(max_diff, d);
          }
        }
      }
      std::printf("| %zu | %.1f | %zu | %d | %d | %.2g |\n", n, noise, all.size(), differ[0], differ[1], max_diff);
      std::fflush(stdout);
    }
  }
}

void print_accuracy_row(const char* label, const Accuracy& a) {
  std::printf("| %s | %.3g | %.3g | %.3g | %.3g | %.1f | %.1f | %d | %d |\n", label, a.mean, a.median, a.p95, a.max,
              a.iterations, a.subcloud, a.misses, a.caps);
}

void accuracy_tables(int rays, bool quick) {
  std::printf("\n## Accuracy against the exact intersection, R in mm (paper's Table 2: thick clouds, N = 10,000)\n\n");
  std::printf("| r mm | method | mean R | median R | 95%% R | max R | iterations | final sub-cloud | misses | caps |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<Ray> near = make_rays(rays, false, 5);
  for (double noise : {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.2, 4.0}) {
    const Cloud cloud = bench::patch_cloud(10000, noise);
    const ProjectionContext context(cloud);
    for (auto m : {ProjectionMethod::paper, ProjectionMethod::robust}) {
      const std::string label = std::to_string(noise).substr(0, 3) + " | " + to_string(m);
      print_accuracy_row(label.c_str(), accuracy(context, near, bench::method_options(m)));
    }
    std::fflush(stdout);
  }
  std::printf("\n## Accuracy on thin clouds (paper's Table 1), R in mm\n\n");
  std::printf("| N | method | mean R | median R | 95%% R | max R | iterations | final sub-cloud | misses | caps |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::size_t> sizes{10000, 30000, 100000, 300000};
  if (quick) sizes = {10000, 100000};
  for (std::size_t n : sizes) {
    const Cloud cloud = bench::patch_cloud(n, 0);
    const ProjectionContext context(cloud);
    for (auto m : {ProjectionMethod::paper, ProjectionMethod::robust}) {
      const std::string label = std::to_string(n) + " | " + to_string(m);
      print_accuracy_row(label.c_str(), accuracy(context, near, bench::method_options(m)));
    }
    std::fflush(stdout);
  }
  std::printf("\n## From camera distance (vertices 200-1000 mm away), R in mm, N = 100,000\n\n");
  std::printf("| noise r mm | method | mean R | median R | 95%% R | max R | iterations | final sub-cloud | misses | caps |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<Ray> far = make_rays(rays, true, 6);
  for (double noise : {0.0, 2.0}) {
    const Cloud cloud = bench::patch_cloud(100000, noise);
    const ProjectionContext context(cloud);
    for (auto m : {ProjectionMethod::paper, ProjectionMethod::robust}) {
      const std::string label = std::to_string(noise).substr(0, 3) + " | " + to_string(m);
      print_accuracy_row(label.c_str(), accuracy(context, far, bench::method_options(m)));
    }
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int rays = 400;
  std::vector<std::size_t> sizes{10000, 100000, 300000, 1000000, 5000000};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      quick = true;
      sizes = {10000, 100000, 300000};
      rays = 100;
    } else if (arg == "--rays" && i + 1 < argc) {
      rays = std::atoi(argv[++i]);
    } else if (arg == "--sizes" && i + 1 < argc) {
      sizes.clear();
      std::string list = argv[++i];
      for (std::size_t pos = 0; pos < list.size();) {
        const std::size_t comma = list.find(',', pos);
        sizes.push_back(std::stoul(list.substr(pos, comma - pos)));
        pos = comma == std::string::npos ? list.size() : comma + 1;
      }
    } else {
      std::fprintf(stderr, "usage: projection_bench [--quick] [--sizes N,N,...] [--rays R]\n");
      return 2;
    }
  }
  std::printf("# projection_bench: %u hardware threads\n", std::thread::hardware_concurrency());
  timing_table(sizes, rays);
  agreement_table(quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{10000, 100000}, rays);
  accuracy_tables(rays, quick);
  return 0;
}
