#pragma once
// The style lines a footwear designer draws on a last, computed from its shape (docs/samples.md
// section 2): the topline (the edge of the leg opening round the cone and the back of the heel), the
// vamp line across the instep, a quarter line down each side and the featherline (the edge between
// the bottom and the sides, all round). Each comes as exact points on the surface and as a design
// polyline (draw_curve's input, or DESIGN.json for `cloudcurves draw` and `serve`).
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/sample/shoe_last.h>

#include <string>
#include <vector>

namespace cloudcurves::sample {

struct StyleLine {
  std::string name;            // "topline", "vamp", "quarter_lateral", "quarter_medial", "featherline"
  std::vector<Vec3d> points;   // on the exact surface, in order (mm, the last's frame)
  std::vector<Vec3d> normals;  // exact outward unit normals there
  bool closed = false;         // the topline and the featherline go all round: last joins first
};

// The lines in the order above. The featherline's points lie on the rounded edge where the
// surface turns fastest across it (in vertical planes from the middle of the length); the topline runs 60 mm above
// the heel seat at the back, dips to 42 mm (lateral) and 46 mm (medial) at the sides and meets the
// instep 6 mm below instep_height at the throat.
std::vector<StyleLine> shoe_last_style_lines(const ShoeLast& last);

struct StyleDesign {
  std::string id;           // the line's name
  DesignPolyline polyline;  // vertices standoff mm out along the normal, directions the inward
                            // normals; a closed line repeats its first vertex at the end
};
// The lines as designs to draw onto a sampled cloud of the last (same frame: a cloud from
// sample_shoe_last has origin zero). standoff in mm, > 0.
std::vector<StyleDesign> shoe_last_style_design(const ShoeLast& last, double standoff = 10);

}  // namespace cloudcurves::sample
