#pragma once
// Writing a DESIGN.json (the document parse_design reads): {"polylines": [{"id", "vertices",
// "directions"}]}, world coordinates, as `cloudcurves sample last --design` writes the last's
// style lines and `cloudcurves draw` / `serve` read them.
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/sample/shoe_last.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cloudcurves::app {

struct NamedDesign {
  std::string id;
  DesignPolyline polyline;  // one direction per vertex, or one for all
};

// The sample last's style lines (sample::shoe_last_style_design), named by line.
std::vector<NamedDesign> style_lines_design(const sample::ShoeLast& last);

// The document; coordinates rounded to 1e-4 (mm: far below any scan's spacing) so the file reads.
nlohmann::json design_json(const std::vector<NamedDesign>& design);
// The same document as text for a file: one polyline's members in order (id, vertices,
// directions), one vertex a line.
std::string design_text(const std::vector<NamedDesign>& design);

}  // namespace cloudcurves::app
