// The paper's Tables 1 and 2 (method.md A.3), row by row: four test vertices projected onto thin
// clouds of N = 10k .. 300k points and onto thick clouds of N = 10k with r = 0 .. 4 mm, sampled
// from the B-spline test patch; R is the distance to the exact ray/patch intersection (Newton).
// Each row gives, for the paper's method and for the robust one, the iterations, R, the final
// sub-cloud and the time per projection (the plain O(N) reference, as the paper ran it, and the
// fast path). A summary over a larger random set of rays follows each table.
//
//   paper_tables_bench [--rays R] [--seed S]
//
// The paper does not publish its four vertices; ours are fixed below (spread over the patch, 2 to
// 15 mm off the surface, tilted 0 to 25 degrees from the normal) so every run is comparable.
#include <cloudcurves/project/projection.h>
#include <cloudcurves/sample/bspline_patch.h>
#include <cloudcurves/sample/random.h>

#include "projection_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

using namespace cloudcurves;

namespace {


struct TestVertex {
  double u, v;        // where the axis meets the patch (before the tilt)
  double distance;    // mm from the surface
  double tilt_deg;    // angle between n and the surface normal
  double tilt_dir;    // radians, direction of the tilt in the tangent plane
};

// Table 1's and Table 2's vertices (the paper used different ones for the two experiments).
const TestVertex kTable1Vertices[4] = {
    {0.20, 0.30, 5.0, 0.0, 0.0}, {0.45, 0.70, 10.0, 10.0, 1.0}, {0.70, 0.40, 2.0, 20.0, 2.5}, {0.85, 0.80, 15.0, 25.0, 4.0}};
const TestVertex kTable2Vertices[4] = {
    {0.30, 0.55, 8.0, 5.0, 0.5}, {0.55, 0.25, 12.0, 15.0, 2.0}, {0.60, 0.85, 4.0, 0.0, 0.0}, {0.80, 0.50, 6.0, 25.0, 3.5}};

Ray make_ray(const TestVertex& tv) {
  const auto& patch = sample::paper_test_surface();
  const auto d = patch.first_derivatives(tv.u, tv.v);
  const Vec3d normal = patch.normal(tv.u, tv.v);
  const Vec3d e1 = d.su.normalized(), e2 = normal.cross(e1);
  const double tilt = tv.tilt_deg * M_PI / 180;
  const Vec3d tangent = std::cos(tv.tilt_dir) * e1 + std::sin(tv.tilt_dir) * e2;
  const Vec3d dir = -(std::cos(tilt) * normal + std::sin(tilt) * tangent);
  return {patch.point(tv.u, tv.v) - tv.distance * dir, dir};
}

std::vector<Ray> random_rays(int count, std::uint64_t seed) {
  const auto& patch = sample::paper_test_surface();
  sample::Rng rng(seed);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const double u = rng.uniform(0.1, 0.9), v = rng.uniform(0.1, 0.9);
    const Vec3d dir = -(patch.normal(u, v) + 0.5 * sample::uniform_unit_vector(rng)).normalized();
    rays.push_back({patch.point(u, v) - rng.uniform(0.5, 20) * dir, dir});
  }
  return rays;
}



double error_of(const ProjectionResult& r, const Ray& ray) {
  const auto hit = sample::paper_test_surface().intersect_line(ray.origin, ray.direction);
  if (!hit || r.status == ProjectionStatus::miss) return std::nan("");
  return (r.point - hit->point).norm();
}

const char* short_status(ProjectionStatus s) {
  switch (s) {
    case ProjectionStatus::converged: return "";
    case ProjectionStatus::cloud_point: return " (cloud point)";
    case ProjectionStatus::iteration_cap: return " (cap)";
    case ProjectionStatus::miss: return " (miss)";
  }
  return "";
}

// One table row per test vertex: paper then robust, each with iterations, R, sub-cloud, times.
void vertex_rows(const std::string& label, const ProjectionContext& context, const TestVertex (&vertices)[4]) {
  for (int i = 0; i < 4; ++i) {
    const Ray ray = make_ray(vertices[i]);
    std::printf("| %s | %d ", label.c_str(), i);
    for (auto m : {ProjectionMethod::paper, ProjectionMethod::robust}) {
      const ProjectionOptions o = bench::method_options(m);
      project_point_reference(context, ray, o);  // warm the caches, as for the fast path below
      double t0 = bench::cpu_seconds();
      const ProjectionResult ref = project_point_reference(context, ray, o);
      const double ref_ms = 1e3 * (bench::cpu_seconds() - t0);
      // The fast path is too quick for one call to time: repeat it.
      const int repeats = 200;
      ProjectionResult fast;
      t0 = bench::cpu_seconds();
      for (int k = 0; k < repeats; ++k) fast = project_point(context, ray, o);
      const double fast_ms = 1e3 * (bench::cpu_seconds() - t0) / repeats;
      const double diff = (fast.point - ref.point).norm();
      std::printf("| %d | %.3g%s | %zu | %.2f | %.4f%s ", fast.iterations, error_of(fast, ray), short_status(fast.status),
                  fast.subcloud_size, ref_ms, fast_ms, diff > 1e-6 ? " (differs from reference)" : "");
    }
    std::printf("|\n");
  }
}

struct Summary {
  double mean = 0, median = 0, max = 0, iterations = 0, subcloud = 0, ms = 0;
  int misses = 0;
};

Summary summarise(const ProjectionContext& context, const std::vector<Ray>& rays, ProjectionMethod m) {
  const ProjectionOptions o = bench::method_options(m);
  Summary s;
  std::vector<double> errors;
  const double t0 = bench::cpu_seconds();
  std::vector<ProjectionResult> results;
  for (const Ray& ray : rays) results.push_back(project_point(context, ray, o));
  s.ms = 1e3 * (bench::cpu_seconds() - t0) / static_cast<double>(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    s.iterations += results[i].iterations;
    s.subcloud += static_cast<double>(results[i].subcloud_size);
    const double e = error_of(results[i], rays[i]);
    if (std::isnan(e)) {
      ++s.misses;
    } else {
      errors.push_back(e);
    }
  }
  s.iterations /= static_cast<double>(rays.size());
  s.subcloud /= static_cast<double>(rays.size());
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    for (double e : errors) s.mean += e;
    s.mean /= static_cast<double>(errors.size());
    s.median = errors[errors.size() / 2];
    s.max = errors.back();
  }
  return s;
}

void summary_row(const std::string& label, const ProjectionContext& context, const std::vector<Ray>& rays) {
  std::printf("| %s ", label.c_str());
  for (auto m : {ProjectionMethod::paper, ProjectionMethod::robust}) {
    const Summary s = summarise(context, rays, m);
    std::printf("| %.1f | %.3g | %.3g | %.3g | %.1f | %d | %.4f ", s.iterations, s.mean, s.median, s.max, s.subcloud,
                s.misses, s.ms);
  }
  std::printf("|\n");
  std::fflush(stdout);
}

const char* kVertexHeader =
    "| paper iter | paper R mm | paper sub-cloud | paper ref ms | paper fast ms "
    "| robust iter | robust R mm | robust sub-cloud | robust ref ms | robust fast ms |\n";
const char* kSummaryHeader =
    "| paper iter | paper mean R | paper median R | paper max R | paper sub-cloud | paper misses | paper ms "
    "| robust iter | robust mean R | robust median R | robust max R | robust sub-cloud | robust misses | robust ms |\n";

}  // namespace

int main(int argc, char** argv) {
  int rays = 1000;
  std::uint64_t seed = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--rays" && i + 1 < argc) {
      rays = std::atoi(argv[++i]);
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: paper_tables_bench [--rays R] [--seed S]\n");
      return 2;
    }
  }
  if (rays < 1) {
    std::fprintf(stderr, "paper_tables_bench: --rays must be positive\n");
    return 2;
  }
  const std::vector<std::size_t> sizes{10000, 30000, 60000, 100000, 140000, 200000, 300000};
  const std::vector<double> thickness{0, 0.5, 1, 1.5, 2, 2.5, 3.2, 4};
  const std::vector<Ray> random = random_rays(rays, seed + 100);

  std::printf("# paper_tables_bench: cloud seed %llu, %d random rays; times are thread CPU ms per projection\n",
              static_cast<unsigned long long>(seed), rays);
  std::printf("\n## Table 1: thin clouds, four vertices\n\n| N | i %s", kVertexHeader);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : sizes) {
    const Cloud cloud = bench::patch_cloud(n, 0, seed);
    const ProjectionContext context(cloud);
    vertex_rows(std::to_string(n), context, kTable1Vertices);
    std::fflush(stdout);
  }
  std::printf("\n## Table 1 setting, %d random vertices (0.5-20 mm off, tilted up to ~30 degrees)\n\n| N %s", rays,
              kSummaryHeader);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : sizes) {
    const Cloud cloud = bench::patch_cloud(n, 0, seed);
    const ProjectionContext context(cloud);
    summary_row(std::to_string(n), context, random);
  }

  std::printf("\n## Table 2: thick clouds (N = 10,000, offset r d along the normal, d in [-1, 1]), four vertices\n\n");
  std::printf("| r mm | i %s", kVertexHeader);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (double r : thickness) {
    const Cloud cloud = bench::patch_cloud(10000, r, seed);
    const ProjectionContext context(cloud);
    char label[16];
    std::snprintf(label, sizeof label, "%.1f", r);
    vertex_rows(label, context, kTable2Vertices);
    std::fflush(stdout);
  }
  std::printf("\n## Table 2 setting, %d random vertices\n\n| r mm %s", rays, kSummaryHeader);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (double r : thickness) {
    const Cloud cloud = bench::patch_cloud(10000, r, seed);
    const ProjectionContext context(cloud);
    char label[16];
    std::snprintf(label, sizeof label, "%.1f", r);
    summary_row(label, context, random);
  }
  return 0;
}
