#pragma once
// Distance from points to a set of polylines (ground-truth ridges) through a uniform grid of
// segments: for precision/recall of extracted feature lines.
#include <cloudcurves/core/cloud.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace cloudcurves::sample {

class PolylineDistance {
 public:
  // Copies the segments of `polylines` (each consecutive pair of points) into cells of size
  // `cell` (mm; about the largest query radius is best). Throws Error for a non-positive cell.
  explicit PolylineDistance(const std::vector<std::vector<Vec3d>>& polylines, double cell = 1.0);

  // Distance from p to the nearest segment if it is at most max_distance, else +infinity.
  double distance(const Vec3d& p, double max_distance) const;
  // Brute-force distance to the nearest segment (no limit); +infinity when there are none.
  double distance(const Vec3d& p) const;
  std::size_t segments() const { return a_.size(); }

 private:
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  double cell_;
  std::vector<Vec3d> a_, b_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;
};

}  // namespace cloudcurves::sample
