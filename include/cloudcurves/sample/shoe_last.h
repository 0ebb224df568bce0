#pragma once
// A shoe-last-like closed surface for Part A's designer workflow: a smooth (C-infinity) star-shaped
// surface r(direction) around a centre, with a narrow rounded toe (+x), a wider ball, a rounded
// heel (-x), a flattish bottom (-z) and an instep rising towards the heel. Its implicit value
// f(p) = |p - c| - r((p - c)/|p - c|) is zero exactly on the surface.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>

namespace cloudcurves::sample {

// r is written through the components (x, y, z) of the unit direction d:
//   r^2 = 2 / (a + sqrt(a^2 + 4 b)),  i.e. the positive root of a r^2 + b r^4 = 1, with
//   a = x^2/A^2 + y^2/B^2 + z^2/C^2,   b = (1 - h(z)) z^4 / F^4,   h(z) = (1 + tanh(z / blend)) / 2
//   A = (toe + heel)/2 + (toe - heel)/2 x                  half-length towards the toe / the heel
//   B = width + ball x - narrow x^2                         half-width: widest just ahead of centre
//   C = bottom + (top - instep x - bottom) h(z)             bottom depth below / height above c
// The quartic term b flattens the bottom; every coefficient is a smooth function of d, so the
// surface is smooth everywhere.
struct ShoeLast {
  Vec3d centre = Vec3d::Zero();
  double toe = 150, heel = 120;                // mm from the centre along +x / -x
  double width = 49, ball = 8, narrow = 10;    // mm
  double bottom = 34, top = 92, instep = 24;   // mm
  double flat = 30;                            // F, mm: smaller is flatter
  double blend = 0.3;                          // width of the bottom/top blend in z

  // r(d) for a unit direction d (not checked), and its gradient with respect to d's components.
  double radius(const Vec3d& unit_dir) const;
  Vec3d radius_gradient(const Vec3d& unit_dir) const;
  // d(theta, phi) = (sin theta cos phi, sin theta sin phi, cos theta): theta from +z.
  static Vec3d direction(double theta, double phi);
  Vec3d point(double theta, double phi) const { return point(direction(theta, phi)); }
  Vec3d point(const Vec3d& unit_dir) const { return centre + radius(unit_dir) * unit_dir; }
  // Exact outward unit normal at point(theta, phi).
  Vec3d normal(double theta, double phi) const { return normal(direction(theta, phi)); }
  Vec3d normal(const Vec3d& unit_dir) const;
  // Unit gradient of implicit() at any p != centre: the surface normal for points on it.
  Vec3d normal_at(const Vec3d& p) const;
  // f(p) = |p - c| - r(d): negative inside, zero on the surface, in mm along the ray from c.
  double implicit(const Vec3d& p) const;
  // Area element dA/dOmega = r^2 / (d . n) for the direction d.
  double area_element(const Vec3d& unit_dir) const;
  // Surface bounding box and area, from a dense direction grid (box refined around extremes).
  Box3d bounding_box() const;
  double area() const;
};

// The default last: 270 x 100 x 115 mm, box [-120, 150] x [-50.2, 50.2] x [-24.8, 89.9].
const ShoeLast& shoe_last();

// Area-uniform samples (uniform directions, rejection on the area element). Throws Error for bad
// options.
Cloud sample_shoe_last(const ShoeLast& last, const SampleOptions& options = {});
Cloud sample_shoe_last(const SampleOptions& options = {});

}  // namespace cloudcurves::sample
