#include "side_plane.h"

namespace cloudcurves::features_detail {

bool side_plane(const FeatureInput& input, const std::vector<Neighbour>& found, const SideWindow& w, double side,
                LocalPlane& plane) {
  std::vector<std::uint32_t> members;
  for (const Neighbour& f : found) {
    const Vec3d e = input.positions[f.index].cast<double>() - w.q;
    const double across = side * e.dot(w.u);
    if (across > w.gap && across <= w.width && std::abs(e.dot(w.t)) <= w.along &&
        std::abs(e.dot(w.n)) <= w.max_rise * across + w.slack)
      members.push_back(f.index);
  }
  if (members.size() < 6) return false;
  plane = fit_local_plane(input.positions, members.data(), members.size());
  return !plane.fit.degenerate;
}

}  // namespace cloudcurves::features_detail
