#pragma once
// The construction behind every stone-tool family: a tapered-ellipsoid blank knapped by margin
// scars along its outline and face scars over its faces, with the same checks for each family
// (thick_enough, visible facets, a sharp outline). A family is a KnappingPlan: the blank's size and
// the ranges its scars are drawn from. The defaults are the handaxe's (make_stone_tool). Internal
// to the library.
#include <cloudcurves/sample/stone_tool.h>

#include <cstdint>

namespace cloudcurves::sample::detail {

struct Range {
  double lo, hi;
};

struct KnappingPlan {
  const char* function = "make_stone_tool";  // names the caller in errors
  // The blank's exact box (mm) and its taper k (convex for k <= 0.6).
  double length = 120, width = 70, thickness = 25, taper = 0.5;
  int max_scars_per_face = 40;
  double margin_share = 0.75;  // of a face's scars on the margin (rounded; at least 3)
  // Margin scars: ball radius, depth reached into the outline point (mm), elevation of the
  // centre's direction above the mid-plane and its tilt along the edge (degrees), slot jitter (of
  // a spacing).
  Range margin_radius{35, 60}, margin_depth{2.5, 4.5}, margin_elevation_deg{52, 66}, margin_tilt_deg{-12, 12};
  double margin_jitter = 0.2;
  // Face scars: where on the face (the sine of the blank parameter's angle from the face's pole),
  // ball radius and depth (mm).
  Range face_reach{0.1, 0.6}, face_radius{35, 60}, face_depth{1.0, 2.5};
  double face_spacing = 0;  // mm, least distance between the impact points of one face's face scars
  double min_visible_area = 40;  // mm^2: scars showing less are dropped, least visible first
  // Outline repair (where the outline is still the blank's rounded margin): at most max_repairs
  // margin scars with these radii and depths, the elevation of margin_elevation_deg. With
  // repair_each_face, an outline point needs a ball from each face (else one from either), and
  // the repair goes on the face that lacks one there.
  int max_repairs = 6;
  bool repair_each_face = false;
  Range repair_radius{45, 60}, repair_depth{3.5, 4.5};
};

// The tool knapped by `plan` (see make_stone_tool for the steps). Deterministic in `seed`. Throws
// Error naming plan.function for scars_per_face outside 1..plan.max_scars_per_face.
StoneTool knap(const KnappingPlan& plan, std::uint64_t seed, int scars_per_face);

}  // namespace cloudcurves::sample::detail
