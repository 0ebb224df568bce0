#include "duplicate_lines.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace cloudcurves::features_detail {

namespace {

// The polyline's points every `step` or closer along it, each with the length it stands for.
void resample(const std::vector<Vec3d>& line, double step, std::vector<Vec3d>& at, std::vector<double>& weight) {
  at.clear();
  weight.clear();
  for (std::size_t k = 1; k < line.size(); ++k) {
    const Vec3d a = line[k - 1], b = line[k];
    const double length = (b - a).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int p = 0; p < pieces; ++p) {
      at.push_back(a + (b - a) * ((p + 0.5) / pieces));
      weight.push_back(length / pieces);
    }
  }
}

// Kept points hashed into cubes of side `radius`: a point within radius of a query lies in one of
// the 27 cubes around the query's.
class KeptPoints {
 public:
  explicit KeptPoints(double radius) : radius_(radius) {}
  void add(const Vec3d& p) { cells_[key(cell(p))].push_back(p); }
  bool near(const Vec3d& q) const {
    const std::array<std::int64_t, 3> c = cell(q);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (const Vec3d& p : it->second)
            if ((p - q).squaredNorm() <= radius_ * radius_) return true;
        }
    return false;
  }

 private:
  std::array<std::int64_t, 3> cell(const Vec3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / radius_)), static_cast<std::int64_t>(std::floor(p.y() / radius_)),
            static_cast<std::int64_t>(std::floor(p.z() / radius_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    // 21 bits per axis: cells of a spacing cover a million spacings per axis before wrapping,
    // and a wrap only costs a few distance tests.
    const auto part = [](std::int64_t v) { return static_cast<std::uint64_t>(v) & ((1u << 21) - 1); };
    return part(c[0]) | part(c[1]) << 21 | part(c[2]) << 42;
  }
  double radius_;
  std::unordered_map<std::uint64_t, std::vector<Vec3d>> cells_;
};

double polyline_length(const std::vector<Vec3d>& line) {
  double length = 0;
  for (std::size_t k = 1; k < line.size(); ++k) length += (line[k] - line[k - 1]).norm();
  return length;
}

}  // namespace

std::vector<bool> duplicate_lines(const std::vector<std::vector<Vec3d>>& polylines, double radius,
                                  double min_fraction) {
  std::vector<bool> duplicate(polylines.size(), false);
  if (!(radius > 0) || !std::isfinite(radius)) return duplicate;
  std::vector<double> length(polylines.size());
  for (std::size_t i = 0; i < polylines.size(); ++i) length[i] = polyline_length(polylines[i]);
  std::vector<std::size_t> order(polylines.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return length[a] > length[b]; });
  KeptPoints kept(radius);
  std::vector<Vec3d> at;
  std::vector<double> weight;
  for (std::size_t i : order) {
    resample(polylines[i], 0.25 * radius, at, weight);
    if (at.empty()) continue;
    double covered = 0, total = 0;
    for (std::size_t k = 0; k < at.size(); ++k) {
      total += weight[k];
      if (kept.near(at[k])) covered += weight[k];
    }
    if (total > 0 && covered >= min_fraction * total) {
      duplicate[i] = true;
      continue;
    }
    for (const Vec3d& p : at) kept.add(p);
  }
  return duplicate;
}

}  // namespace cloudcurves::features_detail
