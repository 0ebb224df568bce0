#pragma once
// Options shared by every sample generator.
#include <cstddef>
#include <cstdint>

namespace cloudcurves::sample {

// The distribution of d in SampleOptions' noise * d.
enum class NoiseModel {
  uniform,   // d uniform in [-1, 1): method.md A.3's thick cloud, |offset| <= noise
  gaussian,  // d standard normal: noise is the standard deviation (a scanner-like error)
};

struct SampleOptions {
  std::size_t points = 100000;  // exactly this many points
  std::uint64_t seed = 1;       // same seed, same bytes (on any thread count)
  double noise = 0;             // thick cloud (method.md A.3): each point moves along the exact surface
                                // normal by noise * d, d uniform in [-1, 1) (cloud units, mm)
  bool normals = false;         // store the exact outward unit normals (of the unmoved point)
  NoiseModel noise_model = NoiseModel::uniform;  // or d standard normal (noise = its sigma); last,
                                                 // so that {points, seed, noise, normals} still works
};

// Throws cloudcurves::Error naming `function` for points == 0 or a negative, NaN or infinite
// noise.
void validate(const SampleOptions& options, const char* function);

}  // namespace cloudcurves::sample
