#pragma once
// Potential feature points (SPEC B.5) and the choice of the threshold sigma.
#include <cloudcurves/features/feature_input.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

// Indices of the ridge points (kappa > sigma) or valley points (kappa < -sigma), ascending, where
// kappa = feature_curvature(k1, k2). Throws Error for a sigma that is not positive and finite.
std::vector<std::uint32_t> feature_points(const FeatureInput& input, FeatureType type, double sigma);

struct AutomaticSigmaOptions {
  double percentile = 90;  // of |kappa| over all points with an estimate
  double size_factor = 20; // floor: sigma >= size_factor / (the cloud's bounding-box diagonal)
};

struct SigmaChoice {
  double sigma = 0;       // max(percentile_value, size_floor)
  double percentile_value = 0;
  double size_floor = 0;
};

// A threshold without units from the user: the larger of a percentile of |kappa| (only the
// strongest tenth of the surface can be feature points, however the cloud is scaled) and
// size_factor / diagonal, which keeps a smooth object with no edges (a plane, a sphere, a pebble)
// from turning its noise into lines. The floor scales with the object: the paper's 0.15 and
// 0.30 per mm on stone tools about 100 mm long are 15 and 30 over their size. Throws Error for an
// empty input, a diagonal that is not positive, or options out of range.
SigmaChoice automatic_sigma(const FeatureInput& input, double diagonal, const AutomaticSigmaOptions& options = {});

}  // namespace cloudcurves
