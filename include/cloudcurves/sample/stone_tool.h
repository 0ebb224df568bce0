#pragma once
// A synthetic knapped stone tool (a handaxe) for Part B, with its ground truth: the solid is a
// convex tapered ellipsoid (the blank) minus a union of balls (the flake scars), so its surface is
// the blank's surface outside every ball (cortex) plus each ball's sphere inside the blank and
// outside the other balls (concave scars). The ridges are exactly the curves where two of these
// pieces meet: circle arcs between two scars, and scar rims on the blank. make_stone_tool makes
// the handaxe; make_biface (biface.h) a thin biface, the same kind of solid.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>

#include <cstdint>
#include <vector>

namespace cloudcurves::sample {

// The blank: X^2 + (Y^2 + Z^2) / (1 - taper X)^2 <= 1 with X = x/a, Y = y/b, Z = z/c (mm). Convex
// for taper <= 0.6; the tip (+x) is pointed, the butt (-x) broad, the faces are +z and -z.
// Parametrised by the unit sphere: point(s) = (a s_x, b s_y (1 - taper s_x), c s_z (1 - taper s_x)).
// make_stone_tool sets b and c so that the blank is exactly 120 x 70 x 25 mm.
struct StoneBlank {
  double a = 60, b = 31.8, c = 11.4, taper = 0.5;

  double implicit(const Vec3d& p) const;  // the polynomial above minus 1: < 0 inside
  Vec3d gradient(const Vec3d& p) const;
  Vec3d normal(const Vec3d& p) const;     // outward unit normal of the level set through p
  double distance(const Vec3d& p) const;  // implicit / |gradient|: first-order signed distance
  Vec3d point(const Vec3d& unit_dir) const;
  double area_element(const Vec3d& unit_dir) const;  // dA/dOmega of point(s)
  // z >= 0 of the +z face above (x, y), or a negative value when (x, y) is outside the outline.
  double face_height(double x, double y) const;
};

// One flake scar: the ball |p - centre| < radius removed from the blank.
struct StoneScar {
  Vec3d centre = Vec3d::Zero();
  double radius = 0;
  int face = 1;          // +1: struck on the +z face, -1: the -z face
  bool margin = false;   // true: bevels the margin (these make the outline), false: face scar
  // A spherical cap {centre + radius u : u . cap_axis >= cap_cos} containing the part of the
  // sphere inside the blank (found on a 1-degree grid, widened by 3 degrees).
  Vec3d cap_axis = Vec3d::UnitZ();
  double cap_cos = -1;
  double visible_area = 0;  // mm^2 of this scar on the final surface (Monte Carlo, ~2%)
};

struct StoneTool {
  static constexpr int kBlank = -1;  // primitive id of the blank; scars are 0..scars.size()-1

  StoneBlank blank;
  std::vector<StoneScar> scars;
  double blank_area_bound = 0;  // upper bound of blank.area_element (1.1 x its max on a 1-degree grid)
  std::uint64_t seed = 1;       // the seed it was made with (its Monte Carlo areas use it)

  // Strictly inside the solid: inside the blank and outside every ball.
  bool inside(const Vec3d& p) const;
  // max(blank.distance(p), max_i (radius_i - |p - centre_i|)): negative inside, zero on the
  // surface; a true distance near scars, first order near the cortex.
  double implicit(const Vec3d& p) const;
  // The primitive whose surface is nearest to p (kBlank or a scar index): for p on the final
  // surface, the piece it lies on.
  int primitive_at(const Vec3d& p) const;
  // Outward normal of the solid on primitive `primitive` at p (blank normal, or towards the
  // scar's centre).
  Vec3d normal_on(int primitive, const Vec3d& p) const;
  // Signed residual of p on primitive's surface: blank.distance(p) or |p - c| - r.
  double residual(int primitive, const Vec3d& p) const;
  // Area of the cortex (the blank's surface outside every ball), by a 360 x 720 quadrature over
  // the blank's sphere parameter (about 1e-3 relative). The tool's whole area is this plus the
  // scars' visible_area.
  double cortex_area() const;
  // The blank's bounding box (the tool's own box is inside it).
  Box3d blank_box() const;
};

// A handaxe of about 111-117 x 61-66 x 25 mm (the blank is 120 x 70 x 25 mm), tip towards +x,
// faces +z (front) and -z (back). Per face, 3/4 of `scars_per_face` (at least 3) are margin scars,
// spaced evenly by arc length along the blank's outline with jitter (the back face's staggered by
// half a spacing), each a ball 35-60 mm in radius reaching 2.5-4.5 mm into the margin point along a
// direction 52-66 degrees above the mid-plane (tilted +-12 degrees along the edge), so its sphere
// bevels the margin at 24-38 degrees and the two faces meet in a sharp sinuous edge; the rest are
// shallow face scars (radius 35-60 mm, 1-2.5 mm deep, over the inner 60% of the face). Candidates
// that would leave less than half the blank's thickness on the central columns are redrawn; scars
// left with under 40 mm^2 visible are dropped (least visible first); then, while some stretch of
// the blank's outline is still rounded, a margin scar is added there (at most 6; kept if it shows
// 10 mm^2), so the edge is sharp all round. Deterministic in `seed`. Throws Error for
// scars_per_face outside 1..40.
StoneTool make_stone_tool(std::uint64_t seed = 1, int scars_per_face = 16);

// Area-uniform samples of the final surface: a primitive is drawn by its proposal measure (the
// blank's bound of area element times 4 pi, each scar's cap area), a point uniform on it, and the
// draw is kept only if it lies on the final surface, so the density is uniform over all pieces.
// Field "primitive" holds kBlank or the scar index. Throws Error for bad options.
Cloud sample_stone_tool(const StoneTool& tool, const SampleOptions& options = {});

// The same cloud with every point's exact (double) position before noise and float rounding:
// ground truth for tests (on the surface to rounding, 1e-13 mm, where the cloud has 1e-5).
struct StoneSamples {
  Cloud cloud;
  std::vector<Vec3d> exact;
};
StoneSamples sample_stone_tool_with_exact(const StoneTool& tool, const SampleOptions& options = {});

// A ground-truth ridge: where primitives a < b meet on the final surface.
struct StoneRidge {
  std::vector<Vec3d> points;  // spaced at most `step`; a closed ridge repeats its first point last
  int primitive_a = StoneTool::kBlank, primitive_b = 0;
  bool closed = false;
  bool outline = false;  // between a +z-face scar and a -z-face scar: the tool's cutting edge
  std::vector<double> dihedral_deg;  // per point: angle between the two pieces' outward normals
                                     // (0 smooth, 90 a right-angled edge)
  double length() const;
};

// All ridges, with points every `step` mm (runs shorter than about min(step, 0.25 mm) between
// junctions may be missed). Each point lies on both primitives within 1e-9 mm and outside every
// other ball. Throws Error for a step that is not positive and finite.
std::vector<StoneRidge> stone_ridges(const StoneTool& tool, double step = 0.5);
// Only the polylines of stone_ridges.
std::vector<std::vector<Vec3d>> ridge_curves(const StoneTool& tool, double step = 0.5);

}  // namespace cloudcurves::sample
