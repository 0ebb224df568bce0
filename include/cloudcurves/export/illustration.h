#pragma once
// Line drawings of a stone tool in the conventions of lithic illustration (method.md B.7):
// orthographic views of the faces (and optionally the sides), drawn to scale with a scale bar;
// the tool's outline and the sharp lines (scar outlines, sharp edges) thick, the other lines thin,
// black on white. The analysis style colours ridges blue and valleys red over a light shaded
// rendering of the points. See docs/illustration.md for the conventions and how it works.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/features/feature_lines.h>

#include <cstddef>
#include <string>
#include <vector>

namespace cloudcurves {

enum class IllustrationStyle {
  lithic,   // black on white: outline and sharp lines thick, other lines thin
  analysis  // ridges blue, valleys red (thick if sharp) over a light grey shading of the points
};

struct IllustrationOptions {
  IllustrationStyle style = IllustrationStyle::lithic;
  // Views, laid out left to right in this order: "front" (looking at one face), "back" (the
  // tool turned over about its vertical axis), "left" and "right" (profiles: the tool turned
  // 90 degrees about its vertical axis so that the left or right edge of the front view faces
  // the viewer). Each name at most once; at least one.
  std::vector<std::string> views = {"front", "back"};
  // true: principal axes of the points, longest vertical (the narrower end up), thinnest the
  // view direction (the front view looks at the more convex face); false: the cloud's axes,
  // x right, y up, the front view looking down -z.
  bool align = true;
  std::string unit = "mm";       // the cloud's unit, written on the scale bar
  double scale = 1;              // drawing millimetres per cloud unit (1: 1:1 for a scan in mm)
  double thick_mm = 0.6;         // outline and sharp lines, at print size
  double thin_mm = 0.2;          // other lines, at print size
  bool valleys = true;           // draw valley lines (thin in the lithic style, like ripples)
  double valley_dash_mm = 0;     // > 0: valleys dashed with dashes and gaps this long; 0 solid
  // Lithic style: parts of lines within this distance (print mm) of the outline are left to the
  // outline, so a cutting edge found as a line does not double it; 0 keeps every part.
  double rim_merge_mm = 0.4;
  double min_run_mm = 0.5;       // visible pieces of lines shorter than this (print mm) are
                                 // dropped (specks where a line grazes the rim)
  double margin_mm = 5;          // around the drawing
  double gap_mm = 10;            // between views
  bool scale_bar = true;
  bool labels = false;           // the view's name under each view
  double font_mm = 2.8;          // scale bar and label text height
  std::string title;             // the SVG's <title>; empty: "cloudcurves illustration"

  // Rasters behind the outline, the visibility test and the shading. Lengths named *_spacings
  // are multiples of the mean point spacing of the rasterised points.
  double spacing = 0;                    // mean nearest-neighbour distance of the cloud (cloud
                                         // units) if known; 0: measured with a k-d tree
  std::size_t max_raster_points = 250000;// larger clouds are rasterised from a deterministic
                                         // random subset of about this many points
  double cell_spacings = 1.5;            // raster cell size
  double closing_spacings = 4;           // pinholes and notches narrower than twice this close
  double depth_tolerance_spacings = 3;   // a line point is visible if it is at most this far
                                         // behind the front-most point of its raster cell (cells
                                         // that see only the far side are refilled first: see
                                         // docs/illustration.md)
  double outline_smoothing_spacings = 5; // sigma of the outline's smoothing along its length
  double min_loop_fraction = 0.002;      // outline loops (parts or holes) with a smaller area
                                         // than this fraction of the largest are dropped
};

struct IllustrationViewReport {
  std::string name;
  std::size_t outline_loops = 0;   // outer loops and holes kept
  std::size_t lines_drawn = 0;     // input lines with at least one visible run in this view
  std::size_t runs = 0;            // visible runs drawn (a line hidden in parts gives several)
  double width = 0, height = 0;    // extent in cloud units
};

struct IllustrationReport {
  Vec3d right = Vec3d::UnitX(), up = Vec3d::UnitY(), toward = Vec3d::UnitZ();  // front view
                                   // frame in the cloud's local axes (toward: towards the viewer)
  double spacing = 0;              // mean spacing of the rasterised points (cloud units)
  double cell = 0;                 // raster cell size (cloud units)
  std::size_t raster_points = 0;   // points rasterised (all, or the subset of a large cloud)
  double scale_bar = 0;            // scale bar length in cloud units (1, 2 or 5 x 10^k)
  double page_width_mm = 0, page_height_mm = 0;
  std::size_t skipped_points = 0;  // line points that were not finite (skipped)
  std::vector<IllustrationViewReport> views;
  double seconds = 0;
};

struct Illustration {
  std::string svg;
  IllustrationReport report;
};

// Draws `lines` on `cloud` (local frame; lines in the same frame: FeatureLine::polyline, or the
// cloud points FeatureLine::points where the polyline is empty). The SVG's width and height are
// in millimetres (the object's extent times options.scale) and its user unit is one print
// millimetre; coordinates have 0.01 mm precision. An empty line list gives the outlines and the
// scale bar. Normals, where the cloud has them, shade the analysis style (else the shading comes
// from the depth raster). Throws Error for an empty cloud, non-finite cloud points, bad options or
// a page over 1e9 mm (1000 km) a side (a scale typed wrong); non-finite line points are skipped
// (counted in the report).
Illustration draw_illustration(const Cloud& cloud, const std::vector<FeatureLine>& lines,
                               const IllustrationOptions& options = {});

// draw_illustration's SVG, written atomically to `path` (nothing appears there on failure).
IllustrationReport write_illustration(const std::string& path, const Cloud& cloud,
                                      const std::vector<FeatureLine>& lines,
                                      const IllustrationOptions& options = {});

// The SVG text alone.
inline std::string illustration_svg(const Cloud& cloud, const std::vector<FeatureLine>& lines,
                                    const IllustrationOptions& options = {}) {
  return draw_illustration(cloud, lines, options).svg;
}

// Drawing millimetres per cloud unit for an object `length` cloud units long: 1 (full size, as
// lithic illustrations are drawn) when `unit` is "mm" and the object is 20 to 400 mm long; else
// the 1, 2 or 5 x 10^k that prints it between 100 and 250 mm long (a CAD part in metres, a
// figurine scanned in unit coordinates). Throws Error for a length that is not positive.
double automatic_scale(double length, const std::string& unit);

// The scale bar's length for an object `length` long: the value 1, 2 or 5 x 10^k nearest (in
// ratio) to 0.3 x length. Throws Error for a length that is not positive and finite.
double scale_bar_length(double length);

// "lithic", "analysis" (names.h); parse throws Error naming the value and the names.
const char* to_string(IllustrationStyle style);
IllustrationStyle parse_illustration_style(const std::string& name);

void validate(const IllustrationOptions& options, const char* function);

}  // namespace cloudcurves
