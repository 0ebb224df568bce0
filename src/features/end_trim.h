#pragma once
// Free line ends that run off their crease onto a face: a crest point a few spacings beside a
// square edge can still be the strongest across its own line direction, and a short spur then
// leaves the edge. Where the planes fitted either side of such a point meet, the crease is more
// than 3 spacings away, or they do not fold at all (place_on_crease's off_crease): it lies beside
// a crease, or on none. Its points are taken off the free end before the ends are closed, so that
// closing extends the line from the crease. Internal to the features module.
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_graph.h>

#include <cstddef>
#include <vector>

namespace cloudcurves::features_detail {

// Removes, from every free end (degree 1) of `graph` inward (at most `max_points`, stopping
// short of a junction), the points that are off the crease, up to the first on it. `points`
// are the feature points of the type (sorted), as place_on_crease takes them. Returns the number
// of points removed.
std::size_t trim_off_crease_ends(FeatureGraph& graph, const FeatureInput& input, const KdTree& tree, double spacing,
                                 const std::vector<float>& strength, const std::vector<std::uint32_t>& points,
                                 double sigma, const CrestOptions& crest, std::size_t max_points = 16);

}  // namespace cloudcurves::features_detail
