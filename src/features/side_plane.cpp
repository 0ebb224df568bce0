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
  if (w.seed_width > 0 && w.inlier > 0) {
    std::vector<std::uint32_t> seed;
    for (std::uint32_t m : members)
      if (side * (input.positions[m].cast<double>() - w.q).dot(w.u) <= w.gap + w.seed_width) seed.push_back(m);
    // The nearer part's plane, refitted to the points on it (a noisy point of the face beyond the
    // far corner can fall into the seed), then to the window's points on it (twice).
    LocalPlane near;
    const auto refit = [&](const std::vector<std::uint32_t>& from) {  // false: near stays as it was
      std::vector<std::uint32_t> on;
      for (std::uint32_t m : from)
        if (std::abs((input.positions[m].cast<double>() - near.centroid).dot(near.fit.normal)) <= w.inlier) on.push_back(m);
      if (on.size() < 6) return false;
      const LocalPlane fitted = fit_local_plane(input.positions, on.data(), on.size());
      if (fitted.fit.degenerate) return false;
      near = fitted;
      return true;
    };
    if (seed.size() >= 6) {
      near = fit_local_plane(input.positions, seed.data(), seed.size());
      if (!near.fit.degenerate) {
        if (refit(seed) && refit(seed) && refit(members)) refit(members);
        plane = near;
        return true;
      }
    }
  }
  plane = fit_local_plane(input.positions, members.data(), members.size());
  return !plane.fit.degenerate;
}

}  // namespace cloudcurves::features_detail
