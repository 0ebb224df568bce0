#pragma once
// Closing open line ends (method.md B.7.1): so that flake scars become closed regions, each free end
// is extended along the tangent of a cubic Bezier fitted to its last points, step by step, each
// step snapped to the nearest cloud point, until the sphere of radius r_p = s_p + d (eq. 5) around
// the new point holds a point of another line, which it joins.
#include <cloudcurves/features/feature_graph.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstddef>

namespace cloudcurves {

struct LineClosingOptions {
  double step = 0;           // length of a step along the tangent (cloud units, > 0)
  double max_length = 0;     // give up (leave the end open) after extending this far (> 0)
  double slice = 0;          // d of eq. 5 (> 0)
  int tail_points = 8;       // points at the end of the line the Bezier is fitted to (>= 3)
  double off_cloud = 0;      // a step whose nearest cloud point is farther than this has left the
                             // cloud: the end stays open (> 0)
  double min_curvature = 0;  // > 0: the snapped points must bend the line's way (kappa x sign)
  int sign = 1;              // by at least this much, but for gaps of at most max_weak, so an
  double max_weak = 0;       // extension bridges a short break in a crease and stops where it
                             // would run out over a face; 0: off
};

struct ClosingResult {
  std::size_t closed = 0;  // ends that joined another line
  std::size_t open = 0;    // ends left open (too short a line, off the cloud, nothing reached)
};

// Extends every free end (degree-1 vertex) of `graph` in place, in ascending order of the end's
// point index. `tree` is over the cloud whose points are input.positions. Throws Error for bad
// options.
ClosingResult close_open_ends(FeatureGraph& graph, const FeatureInput& input, const KdTree& tree,
                              const LineClosingOptions& options);

}  // namespace cloudcurves
