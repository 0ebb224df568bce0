#pragma once
// What feature-line extraction (method.md B.5-B.8) reads per point: views of arrays with one entry per
// cloud point, in the cloud's order, as estimate_curvature produces them. The low-level stages
// take it; front ends call FeaturePipeline (feature_pipeline.h), which builds it. Views, not
// copies: the arrays must outlive every call that takes them.
#include <cloudcurves/core/cloud.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves {

struct FeatureInput {
  std::size_t size = 0;
  const Vec3f* positions = nullptr;  // where the lines run: the cloud's points, local frame
  const float* k1 = nullptr;         // principal curvatures, 1/length, k1 >= k2, convex positive;
  const float* k2 = nullptr;         // NaN where the estimate failed (such points are never features)
  const Vec3f* d1 = nullptr;         // unit principal directions of k1 and k2
  const Vec3f* d2 = nullptr;
  const float* reach = nullptr;      // s_p of method.md B.2: distance to the farthest kept neighbour
  const Vec3f* scanned = nullptr;    // optional: where the points were scanned, when `positions`
                                     // are denoised (null: the positions are the scan)
};

// Throws Error naming `function` when a pointer is null while size > 0.
void validate(const FeatureInput& input, const char* function);

// The curvature that decides ridge or valley (method.md B.5): the principal curvature of larger
// magnitude, signed. NaN if either is NaN.
inline float feature_curvature(float k1, float k2) {
  return (k1 != k1 || k2 != k2) ? k1 + k2 : (k1 >= -k2 ? k1 : k2);
}

// The direction a ridge or valley line runs in at a point: the principal direction of the other
// (smaller-magnitude) curvature.
inline const Vec3f& line_direction(const FeatureInput& in, std::size_t i) {
  return in.k1[i] >= -in.k2[i] ? in.d2[i] : in.d1[i];
}

// Across the line at a point: the principal direction of the larger-magnitude curvature.
inline const Vec3f& across_direction(const FeatureInput& in, std::size_t i) {
  return in.k1[i] >= -in.k2[i] ? in.d1[i] : in.d2[i];
}

enum class FeatureType : std::uint8_t { ridge, valley };
const char* to_string(FeatureType type);  // "ridge", "valley" (names.h)

}  // namespace cloudcurves
