#pragma once
// Drawing curves onto a cloud (method.md A.5-A.7, the paper's Definitions 2-6): a design polyline of
// vertices with projection directions becomes a polyline lying on the cloud, and in the spline
// modes a spline. One entry point, draw_curve, with the definition picked by DrawMode. All points
// are in the cloud's local frame (world = cloud.origin + local). See docs/drawing.md.
#include <cloudcurves/project/projection.h>
#include <cloudcurves/spline/bspline.h>

#include <cstddef>
#include <string_view>
#include <vector>

namespace cloudcurves {

// The designer's d-polyline: vertices p_i with projection directions n_i (method.md A.5).
struct DesignPolyline {
  std::vector<Vec3d> vertices;    // p_i, cloud local frame; at least 2, no two consecutive equal
  std::vector<Vec3d> directions;  // n_i, need not be unit: one per vertex, or one for all
};

// Camera rays (method.md A.4, already in the cloud's local frame) as a design polyline: vertex i is
// rays[i].origin, direction i is rays[i].direction.
DesignPolyline design_from_rays(const std::vector<Ray>& rays);

enum class DrawMode {
  explicit_segments,  // Definition 2: every design edge sampled evenly, each sample projected
  subdivide,          // Definition 3: recursive midpoint subdivision of the projected edges
  smooth,             // Definition 3's nodes, then smooth projection (Definition 4)
  spline,             // Definition 5: interpolating spline, discretised, every node projected
  smooth_spline,      // Definition 6: the same nodes smooth-projected (Definition 4)
};

// "explicit", "subdivide", "smooth", "spline", "smooth-spline" (the table of names.h).
const char* to_string(DrawMode mode);
// The inverse of to_string; throws Error naming the value and the accepted names.
DrawMode parse_draw_mode(std::string_view name);

// Lengths marked "spacings" are multiples of context.spacing(), the cloud's mean point spacing,
// so that one set of defaults fits scans of any density and unit.
struct DrawOptions {
  DrawMode mode = DrawMode::smooth_spline;  // the paper's final product: a smooth curve on the cloud
  ProjectionOptions projection;             // how each node is projected (method.md A.3; robust default)

  // Definition 2 (explicit_segments)
  int samples_per_segment = 16;  // each design edge is cut into this many equal pieces, the
                                 // samples_per_segment - 1 inner points projected; >= 1
  double step_spacings = 0;      // > 0: instead, pieces of at most this length along the projected
                                 // edge (spacings)

  // Definition 3 (subdivide, smooth)
  double eps_spacings = 0.05;         // a midpoint that moves less than this when projected was
                                      // already on the cloud: both halves are final (spacings)
  double min_length_spacings = 2;     // segments shorter than this are final (spacings): below a
                                      // few spacings projections only follow the scan's noise
  int max_depth = 16;                 // subdivision levels at most (an edge is cut into at most
                                      // 2^max_depth pieces), then `capped`

  // Definitions 4 and 6 (smooth, smooth_spline)
  double gamma = 0.5;         // g of method.md A.6 in [0, 1]: 0 plain projections, 1 shortest chain;
                              // the paper's value
  bool fix_vertices = true;   // also keep the design vertices' nodes at their projections (else
                              // only the two end nodes), so the curve passes where the designer
                              // clicked

  // Definitions 5 and 6 (spline, smooth_spline)
  int degree = 3;                         // j of method.md A.7, reduced to min(j, vertices - 1)
  double chord_tolerance_spacings = 0.25; // discretisation: the node polyline stays this close to
                                          // the design spline (spacings)
  double max_segment_spacings = 10;       // and its segments no longer than this (spacings), so
                                          // the projected nodes follow the cloud between them
  double max_turn_deg = 10;               // and the spline's tangent turns at most this between
                                          // neighbouring nodes
  bool design_near_cloud = true;          // first move each design vertex along its own ray to
                                          // standoff_spacings in front of its projection, and
                                          // interpolate those points: the same rays, but the
                                          // spline (and so the tolerances above) at the cloud's
                                          // scale, not the near plane's, and node projections
                                          // that start near the cloud (about 7x faster); false:
                                          // the vertices as given (method.md A.7 literally)
  double standoff_spacings = 10;          // how far in front (spacings; may be 0 or negative)

  // All modes
  std::size_t max_nodes = 100000;  // cap on the nodes of one curve; reaching it sets `capped`
  bool closed = false;             // the curve returns to its first vertex (at least 3 vertices,
                                   // the last unlike the first): polyline modes add the closing
                                   // edge, the spline modes interpolate periodically (no seam
                                   // kink) and the smooth projection runs around the loop
};

enum class CurveStatus {
  complete,  // every node's projection hit the cloud
  partial,   // some nodes missed and were dropped (see DrawnCurve::gaps); at least 2 remain
  failed,    // fewer than 2 nodes hit: points is empty
};

const char* to_string(CurveStatus status);  // "complete", "partial", "failed" (names.h)

struct DrawnCurve {
  DrawMode mode = DrawMode::smooth_spline;
  CurveStatus status = CurveStatus::failed;
  std::vector<Vec3d> points;                 // the p-polyline: nodes that hit, in curve order
  std::vector<Vec3d> directions;             // unit projection direction of each node's ray
  std::vector<ProjectionStatus> node_status; // each node's own projection (converged, cloud_point
                                             // or iteration_cap; misses are not in the polyline)
  std::vector<double> offsets;               // smooth modes: signed distance each node moved along
                                             // its ray away from its projection (t_k); else 0
  std::vector<std::size_t> vertex_nodes;     // per design vertex: its node's index in points, or
                                             // npos when its projection missed
  std::vector<std::size_t> gaps;             // indices i >= 1 where the segment points[i-1]
                                             // points[i] bridges nodes that missed (a hole or an
                                             // edge of the cloud under it) with a straight chord.
                                             // A design vertex that missed is skipped: its
                                             // neighbours' edge is sampled anew (modes 2-4) and
                                             // is a gap only where those samples miss too
  std::size_t missed = 0;                    // nodes whose projection missed (all dropped);
                                             // nodes that land exactly on the previous node are
                                             // merged into it, and not counted
  bool capped = false;                       // max_depth or max_nodes stopped a refinement
  bool closed = false;                       // DrawOptions::closed: points end with a copy of
                                             // points.front(), so the last segment closes the loop
  // Spline modes only (empty otherwise):
  BSplineCurve design_spline;      // the interpolant of the design vertices (moved near the
                                   // cloud with design_near_cloud), not on the cloud; closed:
                                   // of the vertices continued cyclically on both sides, so its
                                   // parameter range is wider than the loop's
  BSplineCurve design_directions;  // the interpolant of the unit directions (evaluate_direction);
                                   // empty when the design has a single direction
  BSplineCurve spline;             // the interpolant (degree `degree`, chord-length parameters)
                                   // of `points`, for exporters that write true splines

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

// Draws `design` onto the cloud of `context` with options.mode (method.md A.5-A.7). Nodes whose
// projection misses the cloud are dropped from the polyline and reported (status, gaps, missed,
// vertex_nodes); a curve with fewer than 2 nodes left is `failed`, not an exception. Throws Error
// naming the argument (and index) for fewer than 2 vertices, a non-finite or repeated consecutive
// vertex, a zero or non-finite direction, a direction count other than 1 or vertices.size(),
// consecutive directions more than 170 degrees apart (their interpolation would vanish), a closed
// design with fewer than 3 vertices or its last vertex equal to its first, gamma
// outside [0, 1] and other bad options, and for bad projection options.
DrawnCurve draw_curve(const ProjectionContext& context, const DesignPolyline& design, const DrawOptions& options = {});

}  // namespace cloudcurves
