#include "support/polyline_distance.h"

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace cloudcurves::sample {
namespace {

double segment_distance2(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

}  // namespace

std::int64_t PolylineDistance::key(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const std::int64_t off = 1 << 20, mask = (1 << 21) - 1;
  return ((i + off) & mask) | (((j + off) & mask) << 21) | (((k + off) & mask) << 42);
}

PolylineDistance::PolylineDistance(const std::vector<std::vector<Vec3d>>& polylines, double cell) : cell_(cell) {
  if (!(cell > 0) || !std::isfinite(cell)) {
    std::ostringstream msg;
    msg << "PolylineDistance: cell=" << cell << " must be positive and finite";
    throw Error(msg.str());
  }
  for (const auto& line : polylines)
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const Vec3d &a = line[k], &b = line[k + 1];
      const auto id = static_cast<std::uint32_t>(a_.size());
      a_.push_back(a);
      b_.push_back(b);
      const Vec3d lo = a.cwiseMin(b) / cell_, hi = a.cwiseMax(b) / cell_;
      for (auto i = static_cast<std::int64_t>(std::floor(lo.x())); i <= static_cast<std::int64_t>(std::floor(hi.x())); ++i)
        for (auto j = static_cast<std::int64_t>(std::floor(lo.y())); j <= static_cast<std::int64_t>(std::floor(hi.y())); ++j)
          for (auto m = static_cast<std::int64_t>(std::floor(lo.z())); m <= static_cast<std::int64_t>(std::floor(hi.z()));
               ++m)
            grid_[key(i, j, m)].push_back(id);
    }
}

double PolylineDistance::distance(const Vec3d& p, double max_distance) const {
  double best2 = max_distance * max_distance;
  bool found = false;
  const Vec3d lo = (p.array() - max_distance).matrix() / cell_, hi = (p.array() + max_distance).matrix() / cell_;
  for (auto i = static_cast<std::int64_t>(std::floor(lo.x())); i <= static_cast<std::int64_t>(std::floor(hi.x())); ++i)
    for (auto j = static_cast<std::int64_t>(std::floor(lo.y())); j <= static_cast<std::int64_t>(std::floor(hi.y())); ++j)
      for (auto m = static_cast<std::int64_t>(std::floor(lo.z())); m <= static_cast<std::int64_t>(std::floor(hi.z())); ++m) {
        const auto it = grid_.find(key(i, j, m));
        if (it == grid_.end()) continue;
        for (std::uint32_t s : it->second) {
          const double d2 = segment_distance2(p, a_[s], b_[s]);
          if (d2 <= best2) best2 = d2, found = true;
        }
      }
  return found ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
}

double PolylineDistance::distance(const Vec3d& p) const {
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < a_.size(); ++s) best2 = std::min(best2, segment_distance2(p, a_[s], b_[s]));
  return std::sqrt(best2);
}

}  // namespace cloudcurves::sample
