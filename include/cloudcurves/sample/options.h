#pragma once
// Options shared by every sample generator.
#include <cstddef>
#include <cstdint>

namespace cloudcurves::sample {

struct SampleOptions {
  std::size_t points = 100000;  // exactly this many points
  std::uint64_t seed = 1;       // same seed, same bytes (on any thread count)
  double noise = 0;             // thick cloud (SPEC A.3): each point moves along the exact surface
                                // normal by noise * d, d uniform in [-1, 1) (cloud units, mm)
  bool normals = false;         // store the exact outward unit normals (of the unmoved point)
};

// Throws cloudcurves::Error naming `function` for points == 0 or a negative, NaN or infinite
// noise.
void validate(const SampleOptions& options, const char* function);

}  // namespace cloudcurves::sample
