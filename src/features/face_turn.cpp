#include <cloudcurves/features/face_turn.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/format.h>

#include <algorithm>
#include <cstdint>

namespace cloudcurves {

namespace {

constexpr std::size_t kMaxSamples = 4096;
constexpr std::size_t kMinSamples = 32;

}  // namespace

FaceTurn face_turn(const FeatureInput& input, const KdTree& tree, double spacing, const std::vector<float>& strength,
                   double sigma, const CrestOptions& options, double sigmas) {
  validate(input, "face_turn");
  validate(options, "face_turn");
  if (!(sigmas >= 0) || !std::isfinite(sigmas))
    throw Error("face_turn: sigmas=" + format_number(sigmas) + " must be >= 0 and finite");
  if (!(sigma >= 0) || !std::isfinite(sigma))
    throw Error("face_turn: sigma=" + format_number(sigma) + " must be >= 0 and finite");
  if (strength.size() != input.size || tree.size() != input.size)
    throw Error("face_turn: " + std::to_string(strength.size()) + " strengths and a tree of " +
                std::to_string(tree.size()) + " points for " + std::to_string(input.size) + " points");
  FaceTurn out;
  if (input.size == 0) return out;
  const std::size_t stride = std::max<std::size_t>(1, input.size / kMaxSamples);
  std::vector<std::uint32_t> candidates;
  for (std::size_t i = 0; i < input.size; i += stride) candidates.push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint8_t> on_face(candidates.size(), 0);
  const float reach = static_cast<float>(2 * options.suppress_radius);
#pragma omp parallel if (candidates.size() > 256)
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 64)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(candidates.size()); ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      tree.radius_unordered(input.positions[candidates[k]], reach, found);
      on_face[k] = std::none_of(found.begin(), found.end(), [&](const Neighbour& f) {
        return !(std::abs(strength[f.index]) <= sigma);  // NaN counts as a feature: not a face
      });
    }
  }
  std::vector<std::uint32_t> faces;
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (on_face[k]) faces.push_back(candidates[k]);
  std::vector<float> turns;
  for (float t : turn_across(input, tree, spacing, faces, options))
    if (std::isfinite(t)) turns.push_back(t);
  out.samples = turns.size();
  if (turns.size() < kMinSamples) return out;
  const float median = upper_median(turns);
  for (float& t : turns) t = std::abs(t - median);
  const float mad = upper_median(turns);
  out.median_deg = median;
  out.mad_deg = mad;
  out.threshold_deg = median + sigmas * 1.4826 * mad;
  return out;
}

}  // namespace cloudcurves
