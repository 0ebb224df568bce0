#pragma once
// Small geometric helpers shared by the stone tool's construction (knapping.cpp), its sampler and
// its ridge tracer (stone_tool.cpp). Internal to the library.
#include <cloudcurves/sample/stone_tool.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace cloudcurves::sample::detail {

constexpr double kDeg = M_PI / 180.0;

// max over X of (1 - k X) sqrt(1 - X^2): the widest section of the blank, relative to b and c.
inline double profile_max(double k) {
  const double x = k == 0 ? 0.0 : (1 - std::sqrt(1 + 8 * k * k)) / (4 * k);
  return (1 - k * x) * std::sqrt(1 - x * x);
}

// Two unit vectors completing `axis` to a right-handed orthonormal frame.
inline void frame(const Vec3d& axis, Vec3d& e1, Vec3d& e2) {
  const Vec3d helper = std::abs(axis.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  e1 = axis.cross(helper).normalized();
  e2 = axis.cross(e1);
}

inline bool inside_ball(const StoneScar& s, const Vec3d& p) {
  return (p - s.centre).squaredNorm() < s.radius * s.radius;
}

// The point of scar s's sphere at height z along its cap axis and angle psi about it (e1, e2 from
// frame(cap_axis)): (z, psi) are equal-area coordinates of the cap.
inline Vec3d cap_point(const StoneScar& s, const Vec3d& e1, const Vec3d& e2, double z, double psi) {
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return s.centre + s.radius * (z * s.cap_axis + r * (std::cos(psi) * e1 + std::sin(psi) * e2));
}

}  // namespace cloudcurves::sample::detail
