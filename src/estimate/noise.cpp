#include <cloudcurves/estimate/noise.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/estimate/normals.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "format.h"

namespace cloudcurves {

double noise_ratio(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours, double spacing,
                   const std::vector<std::uint32_t>& order) {
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("noise_ratio: spacing=" + estimate_detail::num(spacing) + " must be positive and finite");
  const std::size_t n = neighbours.size();
  if (n == 0 || neighbours.k < 2) return 0;
  if (!order.empty() && order.size() != n)
    throw Error("noise_ratio: " + std::to_string(order.size()) + " entries in the order for " + std::to_string(n) + " points");
  const std::size_t stride = std::max<std::size_t>(1, n / 20000);
  const std::size_t most = std::min<std::size_t>(16, neighbours.k);
  std::vector<double> rms((n + stride - 1) / stride, 0);
  std::vector<std::uint32_t> pick;
  if (!order.empty()) {
    for (std::size_t s = 0; s < rms.size(); ++s) pick.push_back(order[s * stride]);
    std::sort(pick.begin(), pick.end());  // the same set, fitted in storage order (faster)
  }
#pragma omp parallel for schedule(static)
  for (std::int64_t s = 0; s < static_cast<std::int64_t>(rms.size()); ++s) {
    const std::size_t i = order.empty() ? static_cast<std::size_t>(s) * stride : pick[static_cast<std::size_t>(s)];
    const std::size_t k = std::min(most, neighbours.count(i));  // its own sheet's (sheets.h)
    std::uint32_t members[17];
    members[0] = static_cast<std::uint32_t>(i);
    std::copy(neighbours.row(i), neighbours.row(i) + k, members + 1);
    const LocalPlane plane = fit_local_plane(points.data(), members, k + 1);
    if (plane.fit.degenerate) continue;
    // The residual of a quadric height field over the PCA plane, so that curvature itself does
    // not read as noise.
    const Vec3d w = plane.fit.normal;
    const Vec3d helper = std::abs(w.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
    const Vec3d u = w.cross(helper).normalized(), v = w.cross(u);
    Eigen::Matrix<double, 17, 6> a;
    Eigen::Matrix<double, 17, 1> b;
    for (std::size_t m = 0; m <= k; ++m) {
      const Vec3d d = points[members[m]].cast<double>() - plane.centroid;
      const double x = d.dot(u), y = d.dot(v);
      a.row(static_cast<Eigen::Index>(m)) << 1, x, y, x * x, x * y, y * y;
      b(static_cast<Eigen::Index>(m)) = d.dot(w);
    }
    const auto rows = static_cast<Eigen::Index>(k + 1);
    if (rows <= 6) continue;
    const Eigen::MatrixXd at = a.topRows(rows);
    const Eigen::VectorXd bt = b.topRows(rows);
    const Eigen::VectorXd coef = at.colPivHouseholderQr().solve(bt);
    rms[s] = std::sqrt((at * coef - bt).squaredNorm() / static_cast<double>(rows - 6));
  }
  return upper_median(rms) / spacing;
}

int smoothing_for_noise(double ratio) {
  if (!(ratio > 0)) return 0;
  return static_cast<int>(std::min(5.0, std::round(12 * ratio)));
}

}  // namespace cloudcurves
