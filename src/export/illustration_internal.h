#pragma once
// Internal: the stages behind draw_illustration (include/cloudcurves/export/illustration.h), one
// source each: illustration_view.cpp (points to rasterise, spacing, the principal frame, view
// axes, the height raster), illustration_outline.cpp (distance transform, closing, contours),
// illustration_visibility.cpp (visible runs of lines), illustration_shading.cpp (the analysis
// style's grey rendering), illustration_svg.cpp (layout and SVG). Tests call these directly.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/export/illustration.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace cloudcurves::illustration_detail {

using Vec2d = Eigen::Vector2d;

// ---- illustration_view.cpp ----

// The points the rasters are made of: all of them, or a deterministic random subset of about
// `max_points` (a hash of the index decides, so scan-line order does not alias). Normals follow.
struct RasterPoints {
  std::vector<Vec3f> points;
  std::vector<Vec3f> normals;  // empty unless the cloud has normals and `with_normals`
  std::size_t source_size = 0;
};
RasterPoints raster_points(const Cloud& cloud, std::size_t max_points, bool with_normals);

// Mean nearest-neighbour distance of `points` (k-d tree, method.md B.6's spacing); for fewer than two
// distinct points a stand-in: the bounding-box diagonal / 100, or 1 for a single location.
double raster_spacing(const std::vector<Vec3f>& points);

// An orthonormal right-handed frame: right x up = toward (towards the front view's viewer).
struct Frame {
  Vec3d centre = Vec3d::Zero();
  Vec3d right = Vec3d::UnitX(), up = Vec3d::UnitY(), toward = Vec3d::UnitZ();
};
// align: principal axes (up the largest, toward the smallest), signs chosen so that the third
// moment along up and along toward is positive (the tail of the distribution: the narrow end, the
// convex face), or where that moment vanishes (a symmetric cloud), so that the axis' largest
// component is positive. Fewer than 3 points or a degenerate covariance: the cloud's axes.
Frame principal_frame(const std::vector<Vec3f>& points, bool align);

struct ViewAxes {
  std::string name;
  Vec3d right, up, toward;  // view coordinates of p: x = p . right, y = p . up, height = p . toward
  Vec2d project(const Vec3d& p) const { return {p.dot(right), p.dot(up)}; }
};
// "front", "back", "left", "right" (see IllustrationOptions::views); Error for other names.
ViewAxes view_axes(const Frame& frame, const std::string& name);

// A regular grid of nodes (i, j) at (x0 + i cell, y0 + j cell) in view coordinates; a point
// belongs to its nearest node (the node's cell).
struct Grid {
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0, cell = 1;
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny; }
  std::size_t at(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  // The node of p; false when p is off the grid or not finite.
  bool node(const Vec2d& p, int& i, int& j) const;
  Vec2d position(double i, double j) const { return {x0 + i * cell, y0 + j * cell}; }
};

struct ViewRaster {
  ViewAxes axes;
  Grid grid;
  double spacing = 0;           // of the rasterised points
  double depth_tolerance = 0;   // cloud units
  double closing_radius = 0;    // cloud units
  double rim_band = 0;          // cloud units: line points this close to the outline are on the
                                // rim, drawn in every view (two cells)
  std::vector<float> height;    // per node: the front-most p . toward of its points; NaN: none
  std::vector<std::uint8_t> mask;   // the closed occupancy (1 inside the outline)
  std::vector<float> rim_distance;  // per node: distance to the outline (cloud units), 0 outside
  std::vector<float> slack;         // per node: the largest height step to a 4-neighbour (cloud
                                    // units, at most 10 cells), added to the depth tolerance
  std::vector<float> normal_sum;    // 3 per node (analysis with normals): sum of the facing
                                    // normals of the points near the front-most depth
  Vec2d min = Vec2d::Zero(), max = Vec2d::Zero();  // extent of the projected points
};

struct RasterSettings {
  double cell = 1, closing_radius = 4, depth_tolerance = 3, spacing = 1;
  double layer_window = 2.5, layer_gap = 6;  // front-layer test (see rasterise), cloud units
  std::size_t max_cells = 4000000;  // the cell grows for a grid larger than this
  bool accumulate_normals = false;
};
// Projects the points, fills `height` (front-most per node), drops the heights of nodes that
// see only the far side (a node whose height is more than layer_gap below another's within
// layer_window), closes the occupancy into `mask` (illustration_outline.cpp), fills the heights
// of the empty and dropped nodes inside it from their neighbours, and measures slack and
// rim_distance.
// Points must be finite and non-empty.
ViewRaster rasterise(const RasterPoints& points, const ViewAxes& axes, const RasterSettings& settings);

// ---- illustration_outline.cpp ----

// Squared Euclidean distance (in cells) from every node to the nearest node where `seed` is
// non-zero (Felzenszwalb & Huttenlocher's separable transform); a huge value when there is none.
std::vector<float> squared_distance_transform(const std::vector<std::uint8_t>& seed, int nx, int ny);

// Morphological closing of `occupied` by a disc of `radius` cells.
std::vector<std::uint8_t> close_mask(const std::vector<std::uint8_t>& occupied, int nx, int ny, double radius);

// A closed outline loop in view coordinates (first point not repeated); area > 0 for an outer
// boundary (counter-clockwise), < 0 for a hole.
struct Loop {
  std::vector<Vec2d> points;
  double area = 0;
};
// The boundary of `mask`: a Gaussian blur (sigma one cell) contoured at one half by marching
// squares (the mask's edge); loops whose |area| is below min_fraction x the largest are dropped;
// each loop smoothed along its length (smooth_loop, `smoothing` in view units) and simplified
// (Douglas-Peucker, `tolerance` in view units). Outer loops first, largest first; holes after
// them, largest first.
std::vector<Loop> trace_outline(const std::vector<std::uint8_t>& mask, const Grid& grid, double min_fraction,
                                double smoothing, double tolerance);
// A closed loop resampled every `step` (about) of arc length and smoothed by a circular Gaussian
// of standard deviation `sigma` (arc length): the jitter of the outermost points goes, shapes
// larger than a few sigma stay (a circle of radius R shrinks by about sigma^2 / 2R).
std::vector<Vec2d> smooth_loop(const std::vector<Vec2d>& loop, double sigma, double step);

double signed_area(const std::vector<Vec2d>& loop);
std::vector<Vec2d> simplify(const std::vector<Vec2d>& line, double tolerance, bool closed);

// ---- illustration_visibility.cpp ----

// The parts of a polyline (cloud local frame) visible in the view: points on the rim (within
// rim_band of the outline) or on the surface facing the viewer (within the depth tolerance of the
// front-most point of their node plus its slack, or of its filled neighbours) and, when
// rim_merge > 0, farther
// than rim_merge (cloud units) from the outline.
// Hidden stretches shorter than merge_gap between visible points count as visible; transitions
// are refined by bisection of the segment; a closed polyline (first point repeated last) visible
// across its seam gives one run; runs shorter than min_run are dropped. Non-finite points end a
// run; their count is added to `skipped`. View coordinates.
struct RunSettings {
  double rim_merge = 0;  // cloud units; 0 keeps lines on the outline
  double merge_gap = 0;  // hidden stretches shorter than this (projected) are drawn through
  double min_run = 0;    // visible runs shorter than this (projected) are dropped
};
std::vector<std::vector<Vec2d>> visible_runs(const ViewRaster& raster, const std::vector<Vec3d>& polyline,
                                             const RunSettings& settings, std::size_t& skipped);
bool visible(const ViewRaster& raster, const Vec3d& p, double rim_merge);

// ---- illustration_shading.cpp ----

// Grey levels, rows top (largest y) first, one pixel per node: a Lambert shading lit from the
// upper left, light (about 165..250) inside the mask, white outside. From the summed normals
// where present, else from the gradient of the height raster.
std::vector<std::uint8_t> shade(const ViewRaster& raster);

// ---- png.cpp ----

// An 8-bit greyscale PNG (zlib for the deflate stream; filters chosen per row).
std::string encode_png_grey(const std::vector<std::uint8_t>& pixels, int width, int height);
std::string base64(const std::string& bytes);

}  // namespace cloudcurves::illustration_detail
