#include <cloudcurves/features/feature_points.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves {

void validate(const FeatureInput& input, const char* function) {
  if (input.size == 0) return;
  if (!input.positions || !input.k1 || !input.k2 || !input.d1 || !input.d2 || !input.reach)
    throw Error(std::string(function) + ": a FeatureInput array is missing (null with size " +
                std::to_string(input.size) + ")");
}

const char* to_string(FeatureType type) { return type == FeatureType::ridge ? "ridge" : "valley"; }

std::vector<std::uint32_t> feature_points(const FeatureInput& input, FeatureType type, double sigma) {
  validate(input, "feature_points");
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw Error("feature_points: sigma=" + std::to_string(sigma) + " must be positive and finite");
  std::vector<std::uint32_t> out;
  const float s = static_cast<float>(sigma);
  for (std::size_t i = 0; i < input.size; ++i) {
    const float kappa = feature_curvature(input.k1[i], input.k2[i]);
    if (type == FeatureType::ridge ? kappa > s : kappa < -s) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

SigmaChoice automatic_sigma(const FeatureInput& input, double diagonal, const AutomaticSigmaOptions& options) {
  validate(input, "automatic_sigma");
  if (!(diagonal > 0) || !std::isfinite(diagonal))
    throw Error("automatic_sigma: diagonal=" + std::to_string(diagonal) + " must be positive and finite");
  if (!(options.percentile >= 0 && options.percentile < 100))
    throw Error("automatic_sigma: percentile=" + std::to_string(options.percentile) + " must be in [0, 100)");
  if (!(options.size_factor >= 0) || !std::isfinite(options.size_factor))
    throw Error("automatic_sigma: size_factor=" + std::to_string(options.size_factor) + " must be >= 0");
  std::vector<float> magnitude;
  magnitude.reserve(input.size);
  for (std::size_t i = 0; i < input.size; ++i) {
    const float kappa = feature_curvature(input.k1[i], input.k2[i]);
    if (std::isfinite(kappa)) magnitude.push_back(std::abs(kappa));
  }
  if (magnitude.empty()) throw Error("automatic_sigma: no point has a curvature estimate");
  const std::size_t rank =
      std::min(magnitude.size() - 1, static_cast<std::size_t>(options.percentile / 100 * static_cast<double>(magnitude.size())));
  std::nth_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(rank), magnitude.end());
  SigmaChoice c;
  c.percentile_value = magnitude[rank];
  c.size_floor = options.size_factor / diagonal;
  c.sigma = std::max(c.percentile_value, c.size_floor);
  if (!(c.sigma > 0)) c.sigma = 1.0 / diagonal;  // every estimate exactly 0 and no floor: still a threshold
  return c;
}

}  // namespace cloudcurves
