#pragma once
// The B-spline of one feature line through its (placed) points (method.md B.8), keeping the
// corners where two creases meet at an angle: there the points are split, each run is fitted on
// its own and the runs are joined end to end into one clamped cubic B-spline with a knot of
// multiplicity 3 at each corner (C0 there, C2 elsewhere). One smooth fit through a corner cuts it,
// by about a spacing on a right angle. Internal to the features module.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/spline/bspline.h>

#include <cstddef>
#include <vector>

namespace cloudcurves::features_detail {

struct LineCorners {
  double window = 0;       // the chords either side of a point that measure its turn (cloud
                           // units; 0: no corners, one fit through all points)
  double min_turn_deg = 60;  // a point turning the line by at least this (between the two chords),
                             // the most within a window, is a corner ...
  double max_straight_rms = 0;  // ... when the runs either side are straight lines: their points
                                // within this x window of them, RMS (0: not tested) ...
  double min_offset = 0;        // ... and the point stands this far (cloud units) off the chord
                                // between the points a window before and after it (above the noise)
};

struct Corner {
  std::size_t index = 0;     // the point of the line nearest the corner
  Vec3d at = Vec3d::Zero();  // the corner: where the lines of the runs either side meet
};

struct SmoothedLine {
  BSplineCurve spline;          // empty when fewer than 2 distinct points
  std::vector<Vec3d> polyline;  // the spline evaluated (every corner included)
  std::size_t corners = 0;
};

// Repeated consecutive points are dropped first (a closed line keeps its repeated end point).
// `points_per_control` >= 1: data points per control point of each run.
SmoothedLine smooth_line(const std::vector<Vec3d>& points, double points_per_control, const LineCorners& corners);

// The corners, in order (never at the first or the last point).
std::vector<Corner> find_corners(const std::vector<Vec3d>& points, const LineCorners& corners);

}  // namespace cloudcurves::features_detail
