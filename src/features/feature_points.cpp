#include <cloudcurves/features/feature_points.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/core/octave_steps.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves {

namespace {

void check_sigma(double sigma) {
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw Error("feature_points: sigma=" + format_number(sigma) + " must be positive and finite");
}

}  // namespace

void validate(const FeatureInput& input, const char* function) {
  if (input.size == 0) return;
  if (!input.positions || !input.k1 || !input.k2 || !input.d1 || !input.d2 || !input.reach)
    throw Error(std::string(function) + ": a FeatureInput array is missing (null with size " +
                std::to_string(input.size) + ")");
}

std::vector<std::uint32_t> feature_points(const FeatureInput& input, FeatureType type, double sigma) {
  validate(input, "feature_points");
  check_sigma(sigma);
  std::vector<float> kappa(input.size);
  for (std::size_t i = 0; i < input.size; ++i) kappa[i] = feature_curvature(input.k1[i], input.k2[i]);
  return feature_points(kappa, type, sigma);
}

std::vector<std::uint32_t> feature_points(const std::vector<float>& strength, FeatureType type, double sigma) {
  check_sigma(sigma);
  std::vector<std::uint32_t> out;
  const float s = static_cast<float>(sigma);
  for (std::size_t i = 0; i < strength.size(); ++i) {
    const float k = strength[i];
    if (type == FeatureType::ridge ? k > s : k < -s) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

std::vector<float> feature_prominence(const FeatureInput& input, const KdTree& tree, double spacing,
                                      const ProminenceOptions& o) {
  validate(input, "feature_prominence");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("feature_prominence: spacing=" + format_number(spacing) + " must be positive and finite");
  if (!(o.inner_spacings >= 0) || !(o.outer_spacings > o.inner_spacings) || !std::isfinite(o.outer_spacings))
    throw Error("feature_prominence: the ring must satisfy 0 <= inner < outer (spacings), got " +
                format_number(o.inner_spacings) + " and " + format_number(o.outer_spacings));
  if (tree.size() != input.size)
    throw Error("feature_prominence: the tree has " + std::to_string(tree.size()) + " points, the input " +
                std::to_string(input.size));
  const std::size_t n = input.size;
  std::vector<float> kappa(n), out(n);
  for (std::size_t i = 0; i < n; ++i) kappa[i] = out[i] = feature_curvature(input.k1[i], input.k2[i]);
  const float inner2 = static_cast<float>(o.inner_spacings * o.inner_spacings * spacing * spacing);
  const float outer = static_cast<float>(o.outer_spacings * spacing);
  const float candidate = static_cast<float>(0.01 / spacing);
#pragma omp parallel
  {
    std::vector<Neighbour> found;
    std::vector<float> ring;
#pragma omp for schedule(dynamic, 1024)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(n); ++s) {
      const auto i = static_cast<std::size_t>(s);
      const float k = kappa[i];
      if (!(std::abs(k) >= candidate)) continue;
      tree.radius_unordered(input.positions[i], outer, found);  // a median: order-free
      ring.clear();
      for (const Neighbour& f : found)
        if (f.dist2 >= inner2 && std::isfinite(kappa[f.index])) ring.push_back(kappa[f.index]);
      if (ring.empty()) continue;  // nothing around it to compare with: kappa as it is
      const float m = upper_median(ring);
      const float p = k > 0 ? k - std::max(0.f, m) : k - std::min(0.f, m);
      out[i] = (p > 0) == (k > 0) ? p : 0.f;
    }
  }
  return out;
}

SigmaChoice automatic_sigma(const FeatureInput& input, double spacing, const AutomaticSigmaOptions& options) {
  validate(input, "automatic_sigma");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("automatic_sigma: spacing=" + format_number(spacing) + " must be positive and finite");
  if (!(options.bend >= 0) || !std::isfinite(options.bend))
    throw Error("automatic_sigma: bend=" + format_number(options.bend) + " must be >= 0");
  if (!(options.noise_factor >= 0) || !std::isfinite(options.noise_factor))
    throw Error("automatic_sigma: noise_factor=" + format_number(options.noise_factor) + " must be >= 0");
  std::vector<float> minor;
  minor.reserve(input.size);
  for (std::size_t i = 0; i < input.size; ++i) {
    const float k1 = input.k1[i], k2 = input.k2[i];
    if (std::isfinite(k1) && std::isfinite(k2)) minor.push_back(k1 >= -k2 ? k2 : k1);
  }
  if (minor.empty()) throw Error("automatic_sigma: no point has a curvature estimate");
  SigmaChoice c;
  c.median = upper_median(minor);
  for (float& m : minor) m = static_cast<float>(std::abs(m - c.median));
  c.mad = upper_median(minor);
  c.noise_floor = options.noise_factor * 1.4826 * c.mad;
  c.bend_floor = options.bend / spacing;
  // In octave steps of sigma x spacing (dimensionless, so it still scales with the cloud): the MAD
  // of a million estimates moves by 1e-4 when a few points change, and sigma is a threshold on
  // every point.
  c.sigma = in_octave_steps(std::max(c.noise_floor, c.bend_floor) * spacing) / spacing;
  if (!(c.sigma > 0)) c.sigma = 1e-3 / spacing;  // every estimate exactly 0 and no floor: still a threshold
  return c;
}

}  // namespace cloudcurves
