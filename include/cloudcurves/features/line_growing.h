#pragma once
// Feature lines by directional growing (method.md B.6, the paper's Algorithm 1): the cloud is cut into
// slabs along an axis and lines grow slab by slab from the potential feature points of one type.
#include <cloudcurves/core/progress.h>
#include <cloudcurves/features/feature_graph.h>
#include <cloudcurves/features/feature_input.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cloudcurves {

struct LineGrowingOptions {
  double slice = 0;                 // d, slab thickness (cloud units, > 0); the pipeline's default is
                                    // 2 x the median spacing (method.md B.6)
  double cluster_distance = 0;      // single-linkage distance that groups a slab's feature points
                                    // into clusters; 0: the slab thickness d
  double max_axis_angle_deg = 60;   // a segment is added only if the new point's line direction is
                                    // within this angle of the axis (method.md B.6: pi/3)
};

// One pass of Algorithm 1 along `axis` (unit; +axis or -axis as given): the segments it adds, as
// edges between the indices of `points` (the potential feature points of one type, ascending
// cloud indices). Deterministic; the clusters and candidates are found among `points` only.
// Throws Error for a bad axis or options, or an index outside `input`.
FeatureGraph grow_along_axis(const FeatureInput& input, const std::vector<std::uint32_t>& points, const Vec3d& axis,
                             const LineGrowingOptions& options);

// Algorithm 1 along +a and -a for every axis in `axes` (a subset of "xyz"), merged (LR_a, then
// LR_x + LR_y (+ LR_z)). The passes run in parallel; the result does not depend on the thread
// count. Throws Error for an empty or bad axes string.
FeatureGraph grow_lines(const FeatureInput& input, const std::vector<std::uint32_t>& points, const std::string& axes,
                        const LineGrowingOptions& options);

}  // namespace cloudcurves
