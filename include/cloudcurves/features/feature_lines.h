#pragma once
// Feature lines for illustration, end to end (method.md B.5-B.8): potential feature points, directional
// growing, cleaning, closing open ends, sharp edges, junctions, B-spline smoothing.
#include <cloudcurves/core/progress.h>
#include <cloudcurves/features/face_turn.h>
#include <cloudcurves/features/feature_graph.h>
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/facet_stripes.h>
#include <cloudcurves/features/land_split.h>
#include <cloudcurves/features/feature_points.h>
#include <cloudcurves/features/line_growing.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/spline/bspline.h>

#include <string>
#include <vector>

namespace cloudcurves {

enum class JunctionRule {
  split,     // method.md B.8 as written: every junction ends every branch
  continue_  // beyond the paper (B.7.3): at a junction the two branches that continue each other
             // (within junction_angle_deg of a straight line) are one line, drawn smooth through
             // it, as the outline of the scar removed last; the third ends on it
};
const char* to_string(JunctionRule rule);  // "split", "continue" (names.h)

struct FeatureLineOptions {
  double sigma = 0;                  // method.md B.5 threshold, 1/length, on the strength; 0: automatic
                                     // (see automatic_sigma)
  AutomaticSigmaOptions automatic;
  bool prominence = true;            // strength = curvature above its surroundings
                                     // (feature_prominence); false: kappa itself (method.md B.5)
  ProminenceOptions ring;
  std::string axes = "local";        // local: grow along each point's own line direction from
                                     // the crest points (crest_lines.h), independent of the pose;
                                     // letters of xyz: method.md B.6's slabs along those world axes
                                     // (the paper: xy, its tools were thin)
  double slice_spacings = 2;         // d = this x the spacing (method.md B.6)
  double max_axis_angle_deg = 60;    // method.md B.6: pi/3
  double crest_radius_slices = 3;    // local: a crest point is the strongest across its line
                                     // within this x d; so is the placement's window
  double max_link_slices = 4;        // local: the longest link, x d (r_p = s_p + d when shorter)
  double min_line_spacings = 10;     // lines shorter than this x spacing are removed (method.md B.6),
  double min_line_fraction = 0;      // or than this fraction of the bounding-box diagonal (0: off;
                                     // the diagonal is not robust to stray points)
  double min_branch_spacings = 10;   // branches from a free end to a junction shorter than this
  double min_branch_fraction = 0;    // (x spacing), or this fraction of the diagonal, go
  double strong_factor = 2;          // a line shorter than min_line is kept when its mean
  double min_strong_spacings = 4;    // strength is this x sigma and it is this long (x spacing)
  double thin_radius_slices = 3;     // parallel paths closer than this x d merge into one
  double min_cycle_slices = 20;      // cycles shorter than this x d are broken (ladders between
                                     // parallel paths); scar outlines are far longer
  double junction_merge_slices = 5;  // junctions joined by a link shorter than this x d are one
  bool close_open_ends = true;       // method.md B.7.1
  double close_step_slices = 1;      // step along the end tangent: this x d
  double close_max_slices = 20;      // give up after extending this far (x d); the end stays open
  double close_min_sigma = 0.3;      // the steps must bend the line's way by this x sigma (0: off),
  double close_max_weak_slices = 4;  // but for gaps of at most this x d: a short break in a crease
                                     // is bridged, a run out over a face is not
  bool place_on_crease = true;       // local: move lines across onto the crease between samples,
  double max_off_surface = 1.25;     // but not onto a line that passes farther than this x spacing
                                     // (plus 3 x noise) from every sample: the corner of a chamfer
                                     // or fillet too narrow for the side planes (0: not tested)
  bool trim_off_crease = true;       // local, with placement: free ends that run off the crease
                                     // onto a face are cut back to it, before closing and after
                                     // placement (features/end_trim.h)
  double face_turn_sigmas = 3;       // local, with placement: a line across which the surface turns
                                     // (the median of its points' turns) by no more than the faces
                                     // do, their median turn plus this many robust standard
                                     // deviations, goes: noise on a face (features/face_turn.h; 0: kept)
  bool drop_open_borders = true;     // local: a line along the border of an open scan goes: on one
                                     // side of most of its points no surface, on the other one
                                     // face (features/open_border.h)
  FacetStripeOptions facet_stripes;  // local: the facet edges of a tessellated curved surface go
                                     // (facet_stripes.h); max_turn_deg 0 keeps them
  bool split_lands = true;           // local: a line on a narrow flat between two creases becomes
  LandSplitOptions land_split;       // the two creases' lines (land_split.h)
  double sharp_turn_deg = 60;        // a line is sharp when the surface turns across it by at least
                                     // this (the median over its points of the angle between the
                                     // planes on either side): a tool's cutting edge, a CAD part's
                                     // square edge, not the shallow aretes between flake scars
  double sharp = 0;                  // > 0: the paper's rule instead (method.md B.7.2), K(l) above
  double sharp_factor = 3;           // this (1/length); lines without a measured turn (--axes xy,
                                     // no placement) use it with sharp_factor x sigma
  JunctionRule junctions = JunctionRule::continue_;
  double junction_angle_deg = 35;    // how far from straight two continuing branches may bend
  double points_per_control = 4;     // method.md B.8: line points per B-spline control point
  double corner_turn_deg = 45;       // local: where a line turns by at least this between the chords
                                     // 2 d before and after a point, and the runs either side are
  double corner_straight = 0.1;      // straight (RMS off their lines at most this x 2 d), the
                                     // B-spline keeps a corner (features/line_smoothing.h); 0: off
  double duplicate_spacings = 1;     // local: a line within this x spacing of a longer line of its
                                     // type along 90% of its length is the same crease drawn twice
                                     // and goes (features/duplicate_lines.h; 0: kept)
  double noise = 0;                  // the scan's noise where its points were denoised (RMS, cloud
                                     // units; FeaturePipeline sets it): a corner must stand 3 x
                                     // this off the line's chord to be kept
};

struct FeatureLine {
  FeatureType type = FeatureType::ridge;
  bool sharp = false;                 // drawn thick: turn_deg >= sharp_turn_deg (or the paper's K(l) rule)
  double turn_deg = NAN;              // how far the surface turns across the line, degrees (median
                                      // over its points; NaN: not measured)
  bool closed = false;                // a loop
  double mean_curvature = 0;          // K(l) of method.md B.7.2: mean |strength| over the line's points
  std::vector<std::uint32_t> points;  // cloud point indices, in order (extensions included)
  std::vector<Vec3d> polyline;        // the smoothed line, evaluated (local frame)
  BSplineCurve spline;                // cubic least-squares fit, ends interpolated (local frame)
  int junction_ends = 0;              // ends of this line on a junction (0, 1 or 2)
};

struct FeatureLineReport {
  double sigma = 0, sharp = 0, spacing = 0, slice = 0;
  bool automatic_sigma = false;
  SigmaChoice sigma_choice;            // when automatic
  std::size_t estimated_points = 0;    // points with a curvature estimate (0: collinear or degenerate)
  std::size_t ridge_points = 0, valley_points = 0;
  std::size_t ridge_crests = 0, valley_crests = 0;  // local growing: the crest points linked
  std::size_t closed_ends = 0, open_ends = 0;  // method.md B.7.1 results
  std::size_t facet_stripes = 0;       // lines left out as facet edges (facet_stripes.h)
  std::size_t border_lines = 0;        // lines left out as the border of an open scan (open_border.h)
  std::size_t land_splits = 0;         // lines replaced by the two creases beside them (land_split.h)
  std::size_t trimmed_points = 0;      // line points taken off free ends beside their crease (end_trim.h)
  std::size_t corners = 0;             // corners kept in the lines' B-splines (line_smoothing.h)
  std::size_t duplicate_lines = 0;     // lines left out as copies of a longer one (duplicate_lines.h)
  FaceTurn face_turn;                  // the faces' turn (face_turn.h; threshold 0: not measured)
  std::size_t flat_lines = 0;          // lines left out as turning no more than the faces
  std::size_t junctions = 0, continued_junctions = 0;
  double seconds_growing = 0, seconds_cleaning = 0, seconds_modification = 0, seconds_smoothing = 0;
};

struct FeatureLines {
  std::vector<FeatureLine> lines;  // ridges first, then valleys; each in a deterministic order
  FeatureLineReport report;
};

// Runs method.md B.5-B.8 on per-point estimates. `tree` is over the cloud whose points are
// input.positions (its nearest points snap the closing extensions); `spacing` is its median
// spacing (median_spacing: every length default is a multiple of it). An empty result (a plane, a sphere) is valid.
// Parallel where it pays; the result does not depend on the thread count. Throws Error for bad
// options or inputs; progress stages "growing", "cleaning", "closing", "smoothing".
FeatureLines extract_feature_lines(const FeatureInput& input, const KdTree& tree, double spacing,
                                   const FeatureLineOptions& options = {}, const ProgressFn& progress = {});

void validate(const FeatureLineOptions& options, const char* function);

}  // namespace cloudcurves
