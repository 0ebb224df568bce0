#pragma once
// Feature lines grown along each point's own line direction, so that they do not depend on the
// pose of the cloud (the paper's Algorithm 1, method.md B.6, slices along fixed world axes): the
// potential feature points are first thinned to the crest of their band, then every crest point
// is joined to the nearest crest point ahead of it and behind it along its line direction, and
// the lines are moved across onto the crease between the samples.
#include <cloudcurves/features/feature_graph.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

struct CrestOptions {
  double slice = 0;              // d: the along-line window of one step (cloud units, > 0)
  double suppress_radius = 0;    // a crest point is the strongest of the points across its line
                                 // within this distance (> 0)
  double max_angle_deg = 60;     // a link needs the two line directions within this angle
                                 // (method.md B.6: pi/3)
  double max_link = 0;           // the farthest a link may reach (> 0); r_p = s_p + d (eq. 5)
                                 // is used when shorter
  double max_off_surface = 0;    // place_on_crease: the side planes' line is not taken where it
                                 // passes farther than this from every sample (0: not tested)
};

// The points of `points` (potential feature points of one type, ascending indices) whose
// |strength| is the largest among the points of `points` within suppress_radius of them that lie
// across their line: no farther than slice / 4 along their line direction, or more across than
// along (ties to the lower index). Ascending.
// Throws Error for bad options or indices outside the input.
std::vector<std::uint32_t> crest_points(const FeatureInput& input, const std::vector<float>& strength,
                                        const std::vector<std::uint32_t>& points, const CrestOptions& options);

// Links every crest point to the nearest crest point ahead of it (along +t, its line direction)
// and behind it (along -t) within min(r_p, max_link), inside a 45-degree cone around the line,
// whose own line direction is within max_angle_deg: edges between cloud indices. Independent of
// the pose and of the thread count.
FeatureGraph link_crest_points(const FeatureInput& input, const std::vector<std::uint32_t>& crests,
                               const CrestOptions& options);

// Where each point of `line_points` lies on the crease. A scanned crease lies between samples,
// and the estimates are about as strong over a band a few spacings wide, so the crest point can
// be that far off it. First the point moves across its line (along the principal direction of
// its larger curvature) to the mean across-line offset of the potential feature points `points`
// within suppress_radius and slice / 2 along, weighted by how far their |strength| exceeds sigma:
// the middle of the band. Then, where planes fitted to the cloud points on either side (beyond
// 1.5 spacings, within 2 x suppress_radius across and 2 slices along; only points whose normals
// lie within 90 degrees of the line point's, unless a side then has fewer than 6, so that the
// far face of a thin wall is left out) meet at more than 10 degrees, onto their line of
// intersection, twice; a move of more than 3 spacings is not made, nor one onto a line that
// passes farther than max_off_surface from every cloud point within 2 slices along it (the planes
// of the faces beside a narrow chamfer meet outside the solid: the line stays on the chamfer). Points not in `points`
// (closing extensions) stay where they are. `tree` is over input.positions. With `turn_deg`,
// also the angle in degrees between the two side planes at each placed point (how far the
// surface turns across the line there; NaN where no plane fits on a side or the point was not
// placed). With `off_crease`, 1 at each point off a crease: its side planes meet at more than 10
// degrees along a line more than 3 spacings away (a point on a face beside a crease), or at less
// than 10 degrees as one plane (both sides' points' normals agree and the planes lie less than a
// spacing apart at the point) or with the point's own normal within 10 degrees of both (the
// surface does not fold there: a point out on a face, or on a facet edge of something round
// shallower than that).
std::vector<Vec3d> place_on_crease(const FeatureInput& input, const KdTree& tree, double spacing,
                                   const std::vector<float>& strength, const std::vector<std::uint32_t>& points,
                                   double sigma, const std::vector<std::uint32_t>& line_points,
                                   const CrestOptions& options, std::vector<float>* turn_deg = nullptr,
                                   std::vector<std::uint8_t>* off_crease = nullptr);

// The angle in degrees between the side planes of place_on_crease at each point of `at`, fitted
// where the point lies, across its own line direction, without moving it: what the placement's
// turn reads there (NaN where a side has no plane, or the point has no line direction). Throws
// Error for an index outside the input, a tree over another cloud or bad options.
std::vector<float> turn_across(const FeatureInput& input, const KdTree& tree, double spacing,
                               const std::vector<std::uint32_t>& at, const CrestOptions& options);

void validate(const CrestOptions& options, const char* function);

}  // namespace cloudcurves
