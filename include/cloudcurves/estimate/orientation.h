#pragma once
// Consistent normal orientation (method.md B.1): the sign of curvature tells ridges from valleys, so
// every normal must point out of the object. Propagation over the neighbour graph in the order of
// a minimum spanning tree (Hoppe et al. 1992), then one sign per region, decided by rays
// (visibility, the default) or by the paper's rule of one flip per connected component.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/selection.h>
#include <cloudcurves/index/kdtree.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace cloudcurves {

enum class OrientationMethod {
  visibility,     // propagate within regions that no crease or thin sheet crosses; vote each region
                  // in or out by rays cast along +n and -n (on a closed surface the outward ray
                  // crosses the cloud an even number of times, the inward one an odd number);
                  // orient the rest from the voted regions. Open scans, where no region can be
                  // voted, fall back to outward.
  outward,        // propagate; then per component the sign that makes the flux
                  // sum_i n_i . (p_i - c) positive (c: the component's centroid)
  viewpoint,      // propagate; then per component the sign that most normals face `viewpoint` with
  input_normals,  // no propagation: each normal takes the sign that agrees with the given
                  // reference normal of its point (e.g. a scanner's normals)
};

struct OrientationOptions {
  OrientationMethod method = OrientationMethod::visibility;
  Vec3d viewpoint = Vec3d::Zero();  // viewpoint method: the scanner position, local frame
};

struct OrientationReport {
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::size_t components = 0;           // connected components of the graph (propagation only)
  std::size_t ambiguous_components = 0; // components whose flux or vote was too close to zero to
                                        // decide (flat or saddle-like open patches): their sign
                                        // makes the mean normal's largest coordinate positive
  std::size_t mixed_regions = 0;        // visibility: regions whose voters disagreed (two or more
                                        // each way, each clearly), oriented from those voters
  std::vector<std::uint32_t> component; // per point, 0..components-1; kNone for a NaN normal;
                                        // empty for input_normals
};

// Orients `normals` (unit vectors or NaN, one per point) in place. Propagation: a Prim traversal
// of the graph `graph` (point i is joined to its kept neighbours; the pipeline passes the angle
// criterion's neighbours) that always takes the cheapest edge out of the visited set and gives the
// new point the sign that agrees with the point it was reached from. The cost of edge (i, j) is
// max(sin angle(n_i, n_j) over the lines, |e_ij . n_i|) with e_ij the unit edge direction: Hoppe's
// normal term plus the edge's elevation out of i's tangent plane, which keeps the traversal off
// edges that jump between the two sides of a thin sheet. Costs are quantised into 256 buckets
// (ties go last-in first-out), so the traversal is O(edges) and deterministic (serial).
// A point not reachable from earlier ones through its neighbours' lists but with a visited
// neighbour of its own joins that neighbour's component. NaN normals stay NaN and are skipped.
// Then one flip per component by options.method: outward counts a component as ambiguous when
// |flux| <= 0.1 sum_i |n_i . (p_i - c)| or |flux| <= 1e-3 sum_i |p_i - c|; viewpoint when the
// vote is a tie. `reference` is used by input_normals only: one
// normal per point (a non-finite or zero one leaves that point's sign as it is).
// visibility: the same traversal, but no edge of cost above 0.26 (about 15 degrees) is taken, so
// the components are regions bounded by creases and by the gaps of thin sheets; each region of at
// least max(20, N / 20000) points is voted by 12 of its points (one per 1000 of a larger region,
// at most 64; where those disagree at all, again by one per 200, at most 256), 5 ray pairs each
// (the normal and four directions 25 degrees off it); a ray is on the surface within twice the median
// nearest-neighbour distance of a point. Regions the vote cannot decide, and small ones, are then
// reached from the voted ones by the uncapped traversal; components is then the number of regions
// that hold points, ambiguous_components those left to the outward rule. `tree` holds the
// obstacles for the rays: a tree over `points` or over the cloud they were smoothed from (same
// size); without one, one is built.
// Throws Error for arrays of different sizes, or input_normals without a reference.
OrientationReport orient_normals(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals,
                                 const KeptNeighbours& graph, const OrientationOptions& options = {},
                                 const std::vector<Vec3f>* reference = nullptr, const ProgressFn& progress = {},
                                 const KdTree* tree = nullptr);

}  // namespace cloudcurves
