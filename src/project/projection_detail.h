#pragma once
// The pieces of PointProjection (method.md A.1-A.3) that its implementations share:
// projection.cpp (the API and the batch), paper_reference.cpp (method.md A.3 as written, O(N)),
// paper_fast.cpp (the same iteration over the moment tree) and robust_march.h (the robust
// method's march to the cloud, and the driver of both methods over either implementation).
#include <cloudcurves/project/projection.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>

#include "local_fit.h"
#include "moment_tree.h"

namespace cloudcurves::project_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Shared pieces. Both implementations compute every per-point weight with these two functions, so
// a point's membership test gives the same bits in both.

// The eq. 9 distance |v|^2 + |v x n|^2, squared distance to p plus to the axis, written as
// 2 |v|^2 - (v . n)^2 (the same for unit n; cheaper, and never below |v|^2, so no cancellation).
inline double eq9_q(const Vec3d& v, const Vec3d& n) {
  const double vn = v.dot(n);
  return 2.0 * v.squaredNorm() - vn * vn;
}
inline double eq9_weight(double q, double inv_h2) { return 1.0 / (1.0 + q * inv_h2); }

// eq. 11, clamped to a_max: rounding in a_mean = c0 / count can lift the limit above a_max when
// all weights are equal, which would empty the sub-cloud.
inline double next_limit(double a_mean, double a_max, int iteration) {
  const double limit = iteration < 9 ? a_mean + (a_max - a_mean) / (10 - iteration) : a_mean + (a_max - a_mean) / 2;
  return std::min(limit, a_max);
}

// The unit direction of `ray`; throws Error naming `function` and `which` for a non-finite origin
// or a zero or non-finite direction.
Vec3d unit_direction(const Ray& ray, const char* function, const std::string& which = "ray");

// Throws Error naming `fn` and the option for bad ProjectionOptions.
void validate(const ProjectionOptions& o, const char* fn);

// What the paper's iteration returns before the miss test.
struct PaperOutcome {
  Vec3d point = Vec3d::Constant(kNaN);
  double t = kNaN;
  int iterations = 0;
  std::size_t subcloud = 0;
  ProjectionStatus status = ProjectionStatus::iteration_cap;
};

// method.md A.3 as written, O(N) per iteration, and the brute-force nearest distance
// (paper_reference.cpp).
PaperOutcome paper_reference(const Cloud& cloud, const Vec3d& p0, const Vec3d& n, double h, double eps, int cap);
double nearest_distance_reference(const Cloud& cloud, const Vec3d& x);

// The same iteration over the moment tree, and the nearest distance by its boxes (paper_fast.cpp).
PaperOutcome paper_fast(const MomentTree& tree, const Vec3d& p0, const Vec3d& n, double h, double opening, double eps,
                        int cap);
double nearest_distance_fast(const MomentTree& tree, const Vec3d& x);

// The result of either method: the outcome, or a miss when it lies beyond the miss distance.
inline ProjectionResult finish(PaperOutcome o, double nearest, double miss_distance) {
  ProjectionResult r;
  r.iterations = o.iterations;
  r.subcloud_size = o.subcloud;
  r.nearest_distance = nearest;
  if (!(nearest <= miss_distance)) {
    r.status = ProjectionStatus::miss;
    return r;
  }
  r.point = o.point;
  r.t = o.t;
  r.status = o.status;
  return r;
}

}  // namespace cloudcurves::project_detail
