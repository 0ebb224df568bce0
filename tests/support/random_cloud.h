#pragma once
// Deterministic random clouds for tests (own generator, so values are the same everywhere).
#include <cloudcurves/core/cloud.h>

#include <cstdint>

namespace cloudcurves::test {

// splitmix64: small, fast, and identical on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

inline Cloud random_cloud(std::size_t n, std::uint64_t seed, float extent = 10.f) {
  Rng rng(seed);
  Cloud cloud;
  cloud.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    cloud.points.emplace_back(static_cast<float>(rng.uniform(0, extent)), static_cast<float>(rng.uniform(0, extent)),
                              static_cast<float>(rng.uniform(0, extent)));
  return cloud;
}

}  // namespace cloudcurves::test
