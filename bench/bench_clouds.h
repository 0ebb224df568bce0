#pragma once
// Clouds for benchmarks: points on a smooth closed surface (a bumpy ellipsoid, 200 x 100 x 60),
// optionally shuffled so they are in no spatial order, as scanner files often are not.
#include <cloudcurves/core/cloud.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cloudcurves::bench {

inline std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline double unit(std::uint64_t& s) { return static_cast<double>(splitmix(s) >> 11) * (1.0 / 9007199254740992.0); }

inline Cloud surface_cloud(std::size_t n, bool shuffled, std::uint64_t seed = 1) {
  Cloud cloud;
  cloud.points.resize(n);
  std::uint64_t s = seed;
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform direction, then a bumpy radial scale of an ellipsoid.
    const double z = 2 * unit(s) - 1, phi = 2 * M_PI * unit(s), r = std::sqrt(1 - z * z);
    const double x = r * std::cos(phi), y = r * std::sin(phi);
    const double bump = 1 + 0.05 * std::sin(7 * x) * std::cos(5 * y) * std::sin(3 * z);
    cloud.points[i] = Vec3f(static_cast<float>(100 * x * bump), static_cast<float>(50 * y * bump),
                            static_cast<float>(30 * z * bump));
  }
  if (!shuffled) {
    // Generation order is already random; "unshuffled" sorts by x as a scan-line order would.
    std::sort(cloud.points.begin(), cloud.points.end(), [](const Vec3f& a, const Vec3f& b) { return a.x() < b.x(); });
  }
  return cloud;
}

}  // namespace cloudcurves::bench
