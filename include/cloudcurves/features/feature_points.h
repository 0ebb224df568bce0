#pragma once
// Potential feature points (method.md B.5), the strength they are ranked by, and the choice of the
// threshold sigma.
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

// Indices of the ridge points (kappa > sigma) or valley points (kappa < -sigma), ascending, where
// kappa = feature_curvature(k1, k2) (method.md B.5 as written). Throws Error for a sigma that is not
// positive and finite.
std::vector<std::uint32_t> feature_points(const FeatureInput& input, FeatureType type, double sigma);
// The same on any signed per-point strength (positive: ridge, negative: valley, NaN: never).
std::vector<std::uint32_t> feature_points(const std::vector<float>& strength, FeatureType type, double sigma);

struct ProminenceOptions {
  double inner_spacings = 6;  // the surroundings: points between these distances (x spacing),
  double outer_spacings = 12; // beyond the few spacings over which the fit still sees a crease
};

// Curvature above its surroundings, signed like kappa: for a ridge candidate (kappa > 0),
// kappa - max(0, m); for a valley, kappa - min(0, m), with m the median kappa of the points in
// the ring [inner, outer] x spacing around it (0 where it changes sign). A crease stands out of
// the faces it separates; a cylinder or a sphere is as curved as its surroundings and gives
// about 0, whatever its radius. Points with |kappa| x spacing below 0.01 keep their kappa (they
// cannot pass any threshold); NaN stays NaN. `tree` is over input.positions. Parallel;
// independent of the thread count. Throws Error for bad options or spacing.
std::vector<float> feature_prominence(const FeatureInput& input, const KdTree& tree, double spacing,
                                      const ProminenceOptions& options = {});

struct AutomaticSigmaOptions {
  double bend = 0.02;        // floor: sigma >= bend / spacing. kappa x spacing is the turn of the
                             // normal over one spacing, in radians: 0.02 passes the 10-30 degree
                             // aretes of a stone tool and stays above what sampling alone makes
  double noise_factor = 4.5; // noise rule: sigma >= this x 1.4826 x MAD(kappa_min)
};

struct SigmaChoice {
  double sigma = 0;         // max(noise_floor, bend_floor), in octave steps (core/octave_steps.h)
  double median = 0, mad = 0;  // of kappa_min (the smaller-magnitude principal curvature, signed)
  double noise_floor = 0;   // noise_factor x 1.4826 x MAD
  double bend_floor = 0;    // bend / spacing
};

// A threshold without units from the user, the larger of two scale-free rules. Bend: a feature
// turns the normal by at least `bend` radians per spacing, a rule in the cloud's own sampling
// unit, so scaling the cloud scales sigma and one stray point cannot move it. Noise: along a
// ridge, across a cylinder and on a plane the smaller principal curvature is about zero (or
// constant, on a sphere), so its spread is what noise adds to every estimate; a feature must stand
// well above it. Curved faces do not raise it, as they did a rule on |kappa| itself. Throws Error
// for an input without estimates, a spacing that is not positive, or bad factors.
SigmaChoice automatic_sigma(const FeatureInput& input, double spacing, const AutomaticSigmaOptions& options = {});

}  // namespace cloudcurves
