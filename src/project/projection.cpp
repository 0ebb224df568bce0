// PointProjection (method.md A.1-A.3): the API and the batch. The reference is in
// paper_reference.cpp, the fast path in paper_fast.cpp, the robust method and the driver of both
// methods in robust_march.h.
#include <cloudcurves/project/projection.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "projection_detail.h"
#include "robust_march.h"

namespace cloudcurves {

namespace project_detail {

Vec3d unit_direction(const Ray& ray, const char* function, const std::string& which) {
  if (!ray.origin.allFinite())
    throw Error(std::string(function) + ": " + which + ".origin=" + format_point(ray.origin) + " is not finite");
  const double norm = ray.direction.norm();
  if (!ray.direction.allFinite() || !(norm > 0) || !std::isfinite(norm))
    throw Error(std::string(function) + ": " + which + ".direction=" + format_point(ray.direction) +
                " is zero or not finite");
  return ray.direction / norm;
}

namespace {

void require(bool ok, const char* function, const char* name, double value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << function << ": options." << name << "=" << value << " " << what;
  throw Error(msg.str());
}

}  // namespace

void validate(const ProjectionOptions& o, const char* fn) {
  require(o.h > 0 && std::isfinite(o.h), fn, "h", o.h, "must be positive and finite");
  require(o.eps > 0 && std::isfinite(o.eps), fn, "eps", o.eps, "must be positive and finite");
  require(o.max_iterations >= 1, fn, "max_iterations", o.max_iterations, "must be at least 1");
  require(o.miss_distance >= 0 && std::isfinite(o.miss_distance), fn, "miss_distance", o.miss_distance,
          "must be non-negative and finite");
  require(o.miss_spacings > 0 && std::isfinite(o.miss_spacings), fn, "miss_spacings", o.miss_spacings,
          "must be positive and finite");
  require(o.opening >= 0 && o.opening <= 1, fn, "opening", o.opening, "must be in [0, 1]");
  require(o.fit.neighbours >= 3, fn, "fit.neighbours", o.fit.neighbours, "must be at least 3");
  require(o.fit.max_neighbours >= o.fit.neighbours, fn, "fit.max_neighbours", o.fit.max_neighbours,
          "must be at least fit.neighbours");
  require(o.fit.noise_ratio >= 0 && std::isfinite(o.fit.noise_ratio), fn, "fit.noise_ratio", o.fit.noise_ratio,
          "must be non-negative and finite");
  require(o.fit.max_iterations >= 1, fn, "fit.max_iterations", o.fit.max_iterations, "must be at least 1");
  require(o.method == ProjectionMethod::paper || o.method == ProjectionMethod::robust, fn, "method",
          static_cast<int>(o.method), "is not a ProjectionMethod");
}
}  // namespace project_detail

using namespace project_detail;

double projection_weight(const Vec3d& point, const Vec3d& p, const Vec3d& unit_n, double h) {
  return eq9_weight(eq9_q(point - p, unit_n), 1.0 / (h * h));
}

DirectedProjection directed_projection(const std::vector<Vec3d>& points, const std::vector<double>& weights,
                                       const Ray& vertex) {
  const char* fn = "directed_projection";
  const Vec3d n = unit_direction(vertex, fn, "vertex");
  if (points.size() != weights.size())
    throw Error(std::string(fn) + ": " + std::to_string(points.size()) + " points but " + std::to_string(weights.size()) +
                " weights");
  DirectedProjection out;
  Vec3d c = Vec3d::Zero();
  for (std::size_t m = 0; m < points.size(); ++m) {
    if (!(weights[m] >= 0) || !std::isfinite(weights[m])) {
      std::ostringstream msg;
      msg << fn << ": weights[" << m << "]=" << weights[m] << " is negative or not finite";
      throw Error(msg.str());
    }
    if (!points[m].allFinite()) throw Error(std::string(fn) + ": points[" + std::to_string(m) + "] is not finite");
    out.c0 += weights[m];
    c += weights[m] * points[m];
  }
  if (!(out.c0 > 0)) throw Error(std::string(fn) + ": the weights sum to 0 (no points, or all weights 0)");
  out.t = (c.dot(n) - out.c0 * vertex.origin.dot(n)) / out.c0;  // eq. 3 with |n| = 1
  out.point = vertex.origin + out.t * n;
  return out;
}

ProjectionResult project_point(const ProjectionContext& context, const Ray& ray, const ProjectionOptions& options) {
  validate(options, "project_point");
  const Vec3d n = unit_direction(ray, "project_point");
  const Ray unit_ray{ray.origin, n};
  return project_with(
      context, options, ray.origin, n,
      [&](double h, double eps) { return paper_fast(context.moments(), ray.origin, n, h, options.opening, eps, options.max_iterations); },
      [&](double t, const LocalFitOptions& fo) { return intersect_local_fit(context.tree(), unit_ray, t, fo); },
      [&](const Vec3d& x) { return nearest_distance_fast(context.moments(), x); });
}

ProjectionResult project_point_reference(const ProjectionContext& context, const Ray& ray, const ProjectionOptions& options) {
  validate(options, "project_point_reference");
  const Vec3d n = unit_direction(ray, "project_point_reference");
  const Ray unit_ray{ray.origin, n};
  const Cloud& cloud = context.cloud();
  return project_with(
      context, options, ray.origin, n,
      [&](double h, double eps) { return paper_reference(cloud, ray.origin, n, h, eps, options.max_iterations); },
      [&](double t, const LocalFitOptions& fo) { return intersect_local_fit_reference(cloud, unit_ray, t, fo); },
      [&](const Vec3d& x) { return nearest_distance_reference(cloud, x); });
}

std::vector<ProjectionResult> project_points(const ProjectionContext& context, const std::vector<Ray>& rays,
                                             const ProjectionOptions& options) {
  validate(options, "project_points");
  for (std::size_t i = 0; i < rays.size(); ++i) unit_direction(rays[i], "project_points", "rays[" + std::to_string(i) + "]");
  std::vector<ProjectionResult> results(rays.size());
  const auto count = static_cast<std::int64_t>(rays.size());
  // Each projection is sequential and deterministic, written to its own slot. A projection costs
  // about 20 microseconds, so small batches (Definition 3 projects a few midpoints per level) run
  // on the calling thread: a parallel region's start and barrier cost more than that as soon as
  // the cores are shared with other work.
#pragma omp parallel for schedule(dynamic, 8) if (count >= 64)
  for (std::int64_t i = 0; i < count; ++i) results[i] = project_point(context, rays[i], options);
  return results;
}

}  // namespace cloudcurves
