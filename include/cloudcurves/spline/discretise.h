#pragma once
// Adaptive discretisation of a curve into a polyline (method.md A.7's node set): recursive
// subdivision of the parameter domain until every piece is flat within a chord tolerance, turns
// little and is not too long. Every knot span is cut into a few pieces before any test, so no
// loop or cusp inside a span can hide between two test points.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/spline/bspline.h>

#include <cstddef>
#include <limits>
#include <vector>

namespace cloudcurves {

struct DiscretiseOptions {
  double tolerance = 1e-3;     // cloud units: a piece is split while C at its 1/4, 1/2 or 3/4
                               // parameter is farther than this from the piece's chord
  double max_turn_deg = 10;    // a piece is split while the tangent turns more than this between
                               // its ends (or vanishes there: a cusp), unless the piece is shorter
                               // than `tolerance` altogether; 180 switches the test off
  double max_segment_length = std::numeric_limits<double>::infinity();  // cloud units: pieces
                               // with a longer chord are split (so that a projection of the nodes
                               // follows the surface between them)
  int initial_pieces = 4;      // every non-empty knot span (and every piece between breakpoints)
                               // starts cut into this many equal parameter pieces, >= 1
  int max_depth = 24;          // halvings of an initial piece at most
  std::size_t max_points = 1000000;  // cap on the output (the initial pieces are always kept);
                                     // reaching it stops all further subdivision
};

struct CurveDiscretisation {
  std::vector<double> params;  // increasing, from curve.start() to curve.end()
  std::vector<Vec3d> points;   // C(params[k])
  bool capped = false;         // max_depth or max_points stopped a subdivision that the tests
                               // still asked for; the polyline is then coarser than asked
};

// Discretises `curve` (validated; throws Error for a bad curve). `breakpoints` (parameters inside
// the domain, any order; others are ignored) become nodes too, e.g. the parameters of the
// interpolated design vertices. Throws Error for a non-positive or non-finite tolerance or
// max_segment_length, max_turn_deg outside (0, 180], initial_pieces < 1, max_depth < 0 or
// max_points < 2.
CurveDiscretisation discretise(const BSplineCurve& curve, const DiscretiseOptions& options = {},
                               const std::vector<double>& breakpoints = {});

}  // namespace cloudcurves
