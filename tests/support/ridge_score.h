#pragma once
// Extracted feature lines scored against ground-truth ridges (the stone tools' stone_ridges, a
// box's edges): recall and precision at a distance tolerance, for end-to-end feature tests.
#include "support/polyline_distance.h"

#include <cmath>
#include <vector>

namespace cloudcurves::test {

struct RidgeScore {
  double recall = 0, precision = 0;
};

// recall: the fraction of `truth` vertices within `tolerance` of a segment of `lines`;
// precision: the fraction of `lines` vertices within `tolerance` of a segment of `truth`. Every
// vertex counts alike, so both sides should be sampled finely against the tolerance
// (stone_ridges every 0.5 mm; feature polylines as drawn). Both are 0 when either side has no
// segment. Same coordinates on both sides (add a cloud's origin to its lines first). The
// tolerance must be positive (PolylineDistance throws otherwise).
inline RidgeScore ridge_recall_precision(const std::vector<std::vector<Vec3d>>& lines,
                                         const std::vector<std::vector<Vec3d>>& truth, double tolerance) {
  RidgeScore s;
  const sample::PolylineDistance to_lines(lines, tolerance), to_truth(truth, tolerance);
  if (to_lines.segments() == 0 || to_truth.segments() == 0) return s;
  auto fraction_near = [tolerance](const std::vector<std::vector<Vec3d>>& from, const sample::PolylineDistance& to) {
    std::size_t hit = 0, total = 0;
    for (const auto& l : from)
      for (const Vec3d& p : l) {
        ++total;
        hit += std::isfinite(to.distance(p, tolerance));
      }
    return total ? static_cast<double>(hit) / static_cast<double>(total) : 0.0;
  };
  s.recall = fraction_near(truth, to_lines);
  s.precision = fraction_near(lines, to_truth);
  return s;
}

}  // namespace cloudcurves::test
