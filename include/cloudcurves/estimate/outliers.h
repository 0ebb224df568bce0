#pragma once
// Stray points: a point far from every other, or hovering off the surface its neighbours lie on.
// One such point can wreck every statistic taken over the cloud (its mean spacing, its bounding
// box) and the curvature of the points near it; feature extraction leaves them out.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

struct OutlierOptions {
  int neighbours = 10;        // k: the neighbourhood both tests look at (>= 3)
  double isolation = 6;       // isolated: the k-th neighbour farther than this x its median over the cloud
  double off_surface = 4;     // hovering: farther than this x the median spacing from the plane
                              // fitted to its k neighbours (a point on a 90-degree crease is
                              // about 1 spacing off that plane, on a cube's corner about 1.5)
};

// Flags (1: outlier) per point of the tree's cloud, with `spacing` the cloud's median spacing
// (median_spacing). Scale-free: every distance is relative to the cloud's own medians. Parallel;
// the result does not depend on the thread count. Throws Error for bad options or a spacing that
// is not positive and finite.
std::vector<std::uint8_t> find_outliers(const KdTree& tree, double spacing, const OutlierOptions& options = {});

// The same flags and the median spacing over every point (the median distance to the nearest
// point at a positive distance), from one pass of neighbour queries: the spacing comes from the
// neighbours the test queries anyway; 0, and no flag, when no point has a distinct neighbour among
// its k nearest. Throws Error for bad options.
struct StrayPoints {
  std::vector<std::uint8_t> outlier;
  double spacing = 0;
};
StrayPoints find_stray_points(const KdTree& tree, const OutlierOptions& options = {});
// The same from neighbours found already (find_neighbours over the tree's cloud, at least
// options.neighbours per row: the first of them are the ones the test looks at), with no queries
// of its own: where the estimates need the table anyway, one pass of queries serves both.
// Throws Error for bad options or a table of another size or with too few neighbours.
StrayPoints find_stray_points(const KdTree& tree, const NeighbourIndices& neighbours, const OutlierOptions& options = {});

void validate(const OutlierOptions& options, const char* function);

}  // namespace cloudcurves
