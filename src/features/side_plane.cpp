#include "side_plane.h"

#include <Eigen/Geometry>

namespace cloudcurves::features_detail {

bool side_plane(const FeatureInput& input, const std::vector<Neighbour>& found, const SideWindow& w, double side,
                LocalPlane& plane, Vec3d* mean_normal) {
  std::vector<std::uint32_t> members;
  for (const Neighbour& f : found) {
    const Vec3d e = input.positions[f.index].cast<double>() - w.q;
    const double across = side * e.dot(w.u);
    if (across > w.gap && across <= w.width && std::abs(e.dot(w.t)) <= w.along &&
        std::abs(e.dot(w.n)) <= w.max_rise * across + w.slack) {
      if (w.sheet.squaredNorm() > 0) {
        const Vec3f m = input.d1[f.index].cross(input.d2[f.index]);
        if (!(m.cast<double>().dot(w.sheet) > 0)) continue;
      }
      members.push_back(f.index);
    }
  }
  if (members.size() < 6) return false;
  plane = fit_local_plane(input.positions, members.data(), members.size());
  if (mean_normal) {
    Vec3d sum = Vec3d::Zero();
    std::size_t count = 0;
    for (std::uint32_t m : members) {
      const Vec3f normal = input.d1[m].cross(input.d2[m]);
      if (normal.allFinite()) {
        sum += normal.cast<double>();
        ++count;
      }
    }
    *mean_normal = count ? Vec3d(sum / static_cast<double>(count)) : Vec3d::Zero();
  }
  return !plane.fit.degenerate;
}

}  // namespace cloudcurves::features_detail
