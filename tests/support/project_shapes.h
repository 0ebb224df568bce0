#pragma once
// Shapes, rays and cameras with exact answers for the projection tests.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/project/ray.h>
#include <cloudcurves/sample/random.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>

namespace cloudcurves::test {

// Plane z = 0 sampled on a square grid: (2 half + 1)^2 points at (i * step, j * step, 0),
// |i|, |j| <= half.
inline Cloud grid_plane(int half, double step) {
  Cloud cloud;
  for (int j = -half; j <= half; ++j)
    for (int i = -half; i <= half; ++i)
      cloud.points.emplace_back(static_cast<float>(i * step), static_cast<float>(j * step), 0.f);
  return cloud;
}

// Smallest t >= 0 with |p + t n - centre| = radius (n unit), if any.
inline std::optional<double> ray_sphere(const Vec3d& p, const Vec3d& n, const Vec3d& centre, double radius) {
  const Vec3d d = p - centre;
  const double b = d.dot(n), c = d.squaredNorm() - radius * radius, disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double s = std::sqrt(disc);
  if (-b - s >= 0) return -b - s;
  if (-b + s >= 0) return -b + s;
  return std::nullopt;
}

// Smallest t >= 0 with p + t n on the cylinder x^2 + y^2 = radius^2, |z| <= length / 2 (n unit).
inline std::optional<double> ray_cylinder(const Vec3d& p, const Vec3d& n, double radius, double length) {
  const double a = n.x() * n.x() + n.y() * n.y();
  if (a == 0) return std::nullopt;
  const double b = p.x() * n.x() + p.y() * n.y(), c = p.x() * p.x() + p.y() * p.y() - radius * radius;
  const double disc = b * b - a * c;
  if (disc < 0) return std::nullopt;
  for (double t : {(-b - std::sqrt(disc)) / a, (-b + std::sqrt(disc)) / a})
    if (t >= 0 && std::abs(p.z() + t * n.z()) <= length / 2) return t;
  return std::nullopt;
}

// A ray aimed at the surface point `target` with outward normal `normal`: it starts `distance`
// outside, along the normal tilted randomly by up to about `tilt` (radians-ish), and points back in.
inline Ray ray_towards(const Vec3d& target, const Vec3d& normal, double distance, double tilt, sample::Rng& rng) {
  const Vec3d dir = -(normal + tilt * sample::uniform_unit_vector(rng)).normalized();
  return {target - distance * dir, dir};
}

// three.js / OpenGL matrices, column-major arrays of 16.
using Mat16 = std::array<double, 16>;

inline Mat16 to_array(const Eigen::Matrix4d& m) {
  Mat16 a;
  Eigen::Map<Eigen::Matrix4d>(a.data()) = m;
  return a;
}

// View matrix of a camera at `eye` looking at `target` (gluLookAt).
inline Eigen::Matrix4d look_at(const Vec3d& eye, const Vec3d& target, const Vec3d& up) {
  const Vec3d f = (target - eye).normalized(), s = f.cross(up).normalized(), u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

// gluPerspective: vertical field of view in degrees.
inline Eigen::Matrix4d perspective(double fov_y_deg, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(fov_y_deg * M_PI / 360.0);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

// glOrtho.
inline Eigen::Matrix4d orthographic(double left, double right, double bottom, double top, double near, double far) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2 / (right - left);
  m(1, 1) = 2 / (top - bottom);
  m(2, 2) = -2 / (far - near);
  m(0, 3) = -(right + left) / (right - left);
  m(1, 3) = -(top + bottom) / (top - bottom);
  m(2, 3) = -(far + near) / (far - near);
  return m;
}

}  // namespace cloudcurves::test
