#pragma once
// A shoe last for Part A's designer workflow, built from a last maker's measurements (mm): a
// raised heel seat and toe spring on the bottom, a sharp rounded featherline between the bottom
// and the sides all round, a curved heel, the instep rising from the toe box to the cone (the flat
// top where the leg opening is), and a plan outline that is straighter and fuller on the medial
// side. Left is the mirror image of right. x runs from the heel to the toe, z up (the ground plane
// is z = ground), +y is the medial side of a right last. The surface is the zero set of a smooth
// implicit function and star-shaped about `centre`, so it is sampled by directions from there
// (area-uniform) and has exact normals. docs/samples.md section 2 gives the construction.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <optional>
#include <vector>

namespace cloudcurves::sample {

enum class LastSide { right, left };

// The measurements, in mm (lengths along x, heights above the ground plane). The defaults are a
// men's last of about size 42: 270 x 100 x 115 mm.
struct ShoeLastShape {
  double length = 270;          // heel back to toe tip along x
  double heel_back = -120;      // x of the back of the heel; the toe tip is at heel_back + length
  double ground = -24.8;        // z of the ground plane the ball tread stands on
  double ball_width = 100;      // widest across the ball (medial + lateral), mm
  double heel_width = 64;       // across the heel seat
  double heel_height = 25;      // the heel seat's bottom above the ground (the heel's pitch)
  double toe_spring = 14;       // the toe tip's bottom above the ground
  double toe_height = 22;       // height of the toe box at the tip, above its bottom
  double ball_height = 52;      // top of the last above the ground over the ball tread
  double instep_height = 80;    // top of the last above the ground at the instep (47% of the length)
  double cone_height = 114.7;   // top of the cone above the ground
  double ball_position = 0.70;  // the ball tread, as a fraction of the length from the heel back
  double feather_sharpness = 12;  // exponent of the bottom/side blend, >= 4: larger is a sharper
                                  // featherline (12: a rounding of about 3 mm)
  LastSide side = LastSide::right;
};

// Throws Error naming the member and its value for a shape that cannot be built: non-positive or
// non-finite lengths, ball_position outside [0.55, 0.8], heights out of order (toe_spring +
// toe_height < ball_height < instep_height < cone_height, heel_height < instep_height / 2),
// heel_width > ball_width, ball_width outside [length / 4, length / 2], cone_height above
// 0.6 x length, feather_sharpness outside [4, 40] (proportions outside these are not lasts, and
// the surface may stop being star-shaped about its centre).
void validate(const ShoeLastShape& shape);

// The cross-section of the last at one x, before the ends round it off (the bottom and top are
// where the surface is at the middle of the length; towards the heel and the toe it closes in).
struct LastSection {
  double bottom = 0;        // z of the bottom (heel seat, shank, ball tread, toe spring)
  double top = 0;           // z of the top (cone, instep, toe box)
  double core = 0;          // z the section closes towards at the ends: the toe tip's and heel's height
  double centre_y = 0;      // y of the section's middle (the toe swings to the medial side)
  double medial = 0;        // half-width on the medial side
  double lateral = 0;       // half-width on the lateral side
};

class ShoeLast {
 public:
  explicit ShoeLast(const ShoeLastShape& shape = {});  // validates
  const ShoeLastShape& shape() const { return shape_; }
  // The point the surface is star-shaped about (inside, in the middle of the length); set by the
  // constructor, read-only in spirit (radius() starts from a table of radii about it).
  Vec3d centre;
  // +1 for a right last (medial side +y), -1 for a left one.
  double medial_sign() const { return shape_.side == LastSide::right ? 1.0 : -1.0; }

  LastSection section(double x) const;
  // The smooth implicit function: negative inside, zero on the surface, positive outside (not a
  // distance; a blend of normalised offsets, about 1 / 50 per mm near the surface).
  double field(const Vec3d& p) const;
  Vec3d field_gradient(const Vec3d& p) const;

  // r(d) for a unit direction d (not checked): the surface point is centre + r d. Found by a
  // safeguarded Newton iteration along the ray (relative tolerance 1e-13).
  double radius(const Vec3d& unit_dir) const;
  // The gradient of r with respect to d's components (the implicit function theorem).
  Vec3d radius_gradient(const Vec3d& unit_dir) const;
  // d(theta, phi) = (sin theta cos phi, sin theta sin phi, cos theta): theta from +z.
  static Vec3d direction(double theta, double phi);
  Vec3d point(double theta, double phi) const { return point(direction(theta, phi)); }
  Vec3d point(const Vec3d& unit_dir) const { return centre + radius(unit_dir) * unit_dir; }
  // Exact outward unit normal at point(d).
  Vec3d normal(double theta, double phi) const { return normal(direction(theta, phi)); }
  Vec3d normal(const Vec3d& unit_dir) const;
  // Unit gradient of the field at any p: the surface normal for points on it.
  Vec3d normal_at(const Vec3d& p) const;
  // |p - c| - r((p - c)/|p - c|): negative inside, zero on the surface, in mm along the ray from c.
  double implicit(const Vec3d& p) const;
  // Where the ray from `inside` (a point inside the last) along `direction` leaves the surface:
  // the first crossing, within 1e-9 mm; nullopt when `inside` is not inside.
  std::optional<Vec3d> exit_point(const Vec3d& inside, const Vec3d& direction) const;
  // Area element dA/dOmega = r^2 / (d . n) for the direction d.
  double area_element(const Vec3d& unit_dir) const;
  // Surface bounding box and area, from direction grids (box refined around extremes).
  Box3d bounding_box() const;
  double area() const;

 private:
  ShoeLastShape shape_;
  // r on a grid of directions (z = cos theta by phi), the Newton iteration's starting guess.
  std::vector<double> guess_;
  double radius_from(const Vec3d& unit_dir, double start) const;
  double guess(const Vec3d& unit_dir) const;
};

// The default right last: 270 x 100 x 115 mm, box about [-120, 150] x [-50, 50] x [-24.8, 90].
const ShoeLast& shoe_last();

// The direction proposal sample_shoe_last uses (64 x 128 cells, margin 1.4); `last` must outlive it.
DirectionProposal shoe_last_proposal(const ShoeLast& last);

// Area-uniform samples (uniform directions from the centre, rejection on the area element), exact
// normals. Throws Error for bad options.
Cloud sample_shoe_last(const ShoeLast& last, const SampleOptions& options = {});
Cloud sample_shoe_last(const SampleOptions& options = {});

}  // namespace cloudcurves::sample
