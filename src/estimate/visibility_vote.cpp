#include "visibility_vote.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cloudcurves::estimate_detail {

int crossings(const RayField& field, const Vec3d& origin, const Vec3d& direction) {
  constexpr int kMaxSteps = 20000;
  const double band = field.band;
  Vec3d x = origin;
  bool on_surface = true;  // the ray starts on its own surface and must leave it first
  int count = 0;
  std::uint32_t index = 0;
  float dist2 = 0;
  for (int step = 0; step < kMaxSteps; ++step) {
    if (field.tree->knn(x.cast<float>(), 1, &index, &dist2) == 0) return count;
    const double dist = std::sqrt(static_cast<double>(dist2));
    if (dist < band) {
      if (!on_surface) ++count;
      on_surface = true;
      x += 0.5 * band * direction;
      continue;
    }
    on_surface = false;
    if ((x - field.centre).norm() > field.radius + band) return count;
    // No point lies within `dist` of x, so a step of dist - band cannot skip a surface; a floor
    // keeps grazing rays from crawling.
    x += std::max(dist - band, 0.25 * band) * direction;
  }
  return -1;
}

int visibility_vote(const RayField& field, const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                    const std::vector<std::uint32_t>& members, int samples, std::vector<Voter>* voters) {
  if (voters) voters->clear();
  if (members.empty() || samples <= 0) return 0;
  const std::size_t count = std::min<std::size_t>(members.size(), static_cast<std::size_t>(samples));
  // The normal and four directions tilted 25 degrees from it: a single ray can graze or slip
  // through a hole; five rarely all do.
  const double tilt = 25 * M_PI / 180;
  int vote = 0, decisive = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = members[k * members.size() / count];
    const Vec3d n = normals[i].cast<double>();
    if (!n.allFinite()) continue;
    const Vec3d helper = std::abs(n.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
    const Vec3d e1 = n.cross(helper).normalized(), e2 = n.cross(e1);
    const Vec3d p = points[i].cast<double>();
    int own = 0;
    for (int r = 0; r < 5; ++r) {
      Vec3d d = n;
      if (r > 0) {
        const double phi = (r - 1) * M_PI / 2;
        d = std::cos(tilt) * n + std::sin(tilt) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      }
      const int out = crossings(field, p, d), in = crossings(field, p, -d);
      if (out < 0 || in < 0) continue;
      const bool out_even = out % 2 == 0, in_even = in % 2 == 0;
      if (out_even != in_even) {
        ++decisive;
        vote += out_even ? 1 : -1;
        own += out_even ? 1 : -1;
      }
    }
    if (voters) voters->push_back(Voter{i, own >= 3 ? 1 : (own <= -3 ? -1 : 0)});
  }
  // A few rays that slip through a hole, or a sheet thinner than the band (where no ray can tell
  // in from out), must not decide a region: a clear majority of at least 4 pairs does.
  return std::abs(vote) >= 4 && 2 * std::abs(vote) >= decisive ? vote : 0;
}

}  // namespace cloudcurves::estimate_detail
