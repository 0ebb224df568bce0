// PointProjection's reference implementation (method.md A.3 as written, O(N) per iteration):
// straight loops over the cloud, double accumulation, brute-force nearest points; the ground truth
// the fast path is tested against.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "projection_detail.h"

namespace cloudcurves::project_detail {

PaperOutcome paper_reference(const Cloud& cloud, const Vec3d& p0, const Vec3d& n, double h, double eps, int cap) {
  const double inv_h2 = 1.0 / (h * h);
  std::vector<std::uint32_t> sub(cloud.size());
  std::iota(sub.begin(), sub.end(), 0u);
  std::vector<double> a(cloud.size());
  PaperOutcome out;
  Vec3d p = p0;
  double t_total = 0;
  for (int K = 1; K <= cap; ++K) {
    double c0 = 0;
    Vec3d c = Vec3d::Zero();
    double a_max = -1;
    std::uint32_t k_max = 0;
    for (std::size_t i = 0; i < sub.size(); ++i) {
      const Vec3d pm = cloud.points[sub[i]].cast<double>();
      a[i] = eq9_weight(eq9_q(pm - p, n), inv_h2);
      c0 += a[i];
      c += a[i] * pm;
      if (a[i] > a_max) {  // strict: the first (smallest index) of equal weights wins
        a_max = a[i];
        k_max = sub[i];
      }
    }
    const double t = (c.dot(n) - c0 * p.dot(n)) / c0;  // eq. 3 with |n| = 1
    const Vec3d pp = p + t * n;
    out.iterations = K;
    out.subcloud = sub.size();
    t_total += t;
    if ((pp - p).norm() < eps) {
      out.point = pp;
      out.t = t_total;
      out.status = ProjectionStatus::converged;
      return out;
    }
    if (a_max == 1) {
      out.point = cloud.points[k_max].cast<double>();
      out.t = (out.point - p0).dot(n);
      out.status = ProjectionStatus::cloud_point;
      return out;
    }
    const double limit = next_limit(c0 / static_cast<double>(sub.size()), a_max, K);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < sub.size(); ++i)
      if (a[i] >= limit) sub[kept++] = sub[i];
    sub.resize(kept);
    p = pp;
  }
  out.point = p;
  out.t = t_total;
  out.status = ProjectionStatus::iteration_cap;
  return out;
}

// Brute-force nearest cloud point distance (double).
double nearest_distance_reference(const Cloud& cloud, const Vec3d& x) {
  double best = kInf;
  for (const Vec3f& q : cloud.points) best = std::min(best, (q.cast<double>() - x).squaredNorm());
  return std::sqrt(best);
}

}  // namespace cloudcurves::project_detail
