#include "duplicate_lines.h"

#include <cloudcurves/index/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace cloudcurves::features_detail {

std::vector<bool> duplicate_lines(const std::vector<std::vector<Vec3d>>& polylines, double radius,
                                  double min_fraction) {
  std::vector<bool> duplicate(polylines.size(), false);
  if (!(radius > 0) || !std::isfinite(radius)) return duplicate;
  // Every line's points every quarter radius or closer along it, each with the length it stands
  // for, in one tree.
  Cloud samples;
  std::vector<std::uint32_t> owner;
  std::vector<double> weight, length(polylines.size(), 0);
  std::vector<std::size_t> first(polylines.size() + 1, 0);
  for (std::size_t i = 0; i < polylines.size(); ++i) {
    const std::vector<Vec3d>& line = polylines[i];
    for (std::size_t k = 1; k < line.size(); ++k) {
      const Vec3d a = line[k - 1], b = line[k];
      const double piece = (b - a).norm();
      const int pieces = std::max(1, static_cast<int>(std::ceil(piece / (0.25 * radius))));
      for (int p = 0; p < pieces; ++p) {
        samples.points.push_back((a + (b - a) * ((p + 0.5) / pieces)).cast<float>());
        owner.push_back(static_cast<std::uint32_t>(i));
        weight.push_back(piece / pieces);
      }
      length[i] += piece;
    }
    first[i + 1] = samples.points.size();
  }
  if (samples.points.empty()) return duplicate;
  const KdTree tree(samples);
  std::vector<std::size_t> order(polylines.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return length[a] > length[b]; });
  std::vector<bool> kept(polylines.size(), false);
  std::vector<Neighbour> found;
  for (std::size_t i : order) {
    double covered = 0, total = 0;
    for (std::size_t k = first[i]; k < first[i + 1]; ++k) {
      total += weight[k];
      tree.radius_unordered(samples.points[k], static_cast<float>(radius), found);
      if (std::any_of(found.begin(), found.end(), [&](const Neighbour& f) { return kept[owner[f.index]]; }))
        covered += weight[k];
    }
    if (total > 0 && covered >= min_fraction * total)
      duplicate[i] = true;
    else
      kept[i] = true;
  }
  return duplicate;
}

}  // namespace cloudcurves::features_detail
