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
  double outlier_factor = 6;  // noise rule: sigma >= median(|kappa|) + this x 1.4826 x MAD(|kappa|)
  double size_factor = 20;    // size rule: sigma >= size_factor / (the cloud's bounding-box diagonal)
};

struct SigmaChoice {
  double sigma = 0;        // max(noise_floor, size_floor)
  double median = 0, mad = 0;  // of |kappa| over the points with an estimate
  double noise_floor = 0;  // median + outlier_factor x 1.4826 x MAD
  double size_floor = 0;   // size_factor / diagonal
};

// A threshold without units from the user, the larger of two scale-free rules. Size: a feature
// must bend at least size_factor times more sharply than the object's own size, so a smooth
// object (a plane, a sphere, a pebble) gives no lines; the paper's 0.15 and 0.30 per mm on stone
// tools about 100 mm long are 15 and 30 over their size, and 20 / diagonal is 0.15 per mm for a
// 120 x 70 x 25 mm handaxe. Noise: feature points are outliers of the curvature distribution, whose
// bulk (scar and cortex faces, noise) the median and the median absolute deviation measure
// robustly; on a noisy scan this rule rises above the size rule. Both scale as 1/length, so
// scaling the cloud scales sigma. Throws Error for an empty input (no estimate), a diagonal that
// is not positive, or negative factors.
SigmaChoice automatic_sigma(const FeatureInput& input, double diagonal, const AutomaticSigmaOptions& options = {});

}  // namespace cloudcurves
