#pragma once
// A ratio measured from the cloud, rounded to a step of 1/64 octave (1.1%), so that what it sets
// does not move with the measurement's slightest change (a few stray points, the rounding of a
// rotated cloud's coordinates). Round dimensionless ratios only (a length over another length
// of the same cloud): a rounded length would no longer scale with the cloud.
#include <cmath>

namespace cloudcurves {

// `ratio` rounded to the nearest 2^(k/64). Values that are not positive and finite come back
// unchanged.
inline double in_octave_steps(double ratio) {
  if (!(ratio > 0) || !std::isfinite(ratio)) return ratio;
  return std::exp2(std::round(std::log2(ratio) * 64) / 64);
}

}  // namespace cloudcurves
