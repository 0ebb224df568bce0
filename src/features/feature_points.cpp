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
  if (!(options.outlier_factor >= 0) || !std::isfinite(options.outlier_factor))
    throw Error("automatic_sigma: outlier_factor=" + std::to_string(options.outlier_factor) + " must be >= 0");
  if (!(options.size_factor >= 0) || !std::isfinite(options.size_factor))
    throw Error("automatic_sigma: size_factor=" + std::to_string(options.size_factor) + " must be >= 0");
  std::vector<float> magnitude;
  magnitude.reserve(input.size);
  for (std::size_t i = 0; i < input.size; ++i) {
    const float kappa = feature_curvature(input.k1[i], input.k2[i]);
    if (std::isfinite(kappa)) magnitude.push_back(std::abs(kappa));
  }
  if (magnitude.empty()) throw Error("automatic_sigma: no point has a curvature estimate");
  auto median_of = [](std::vector<float>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return static_cast<double>(*mid);
  };
  SigmaChoice c;
  c.median = median_of(magnitude);
  for (float& m : magnitude) m = static_cast<float>(std::abs(m - c.median));
  c.mad = median_of(magnitude);
  c.noise_floor = c.median + options.outlier_factor * 1.4826 * c.mad;
  c.size_floor = options.size_factor / diagonal;
  c.sigma = std::max(c.noise_floor, c.size_floor);
  if (!(c.sigma > 0)) c.sigma = 1.0 / diagonal;  // every estimate exactly 0 and no floor: still a threshold
  return c;
}

}  // namespace cloudcurves
