#pragma once
// Facet edges of a tessellated curved surface. A CAD part exported as a mesh and sampled (or a
// scan of a part milled in flat passes) turns round a cylinder or fillet in many small creases,
// one per facet; every one is a crease to the estimates, and growing draws them as parallel
// stripes. A line is such a facet edge when, along most of its length, it has a parallel line of
// its own type on either side (within `reach_spacings`) and the surface turns across it by less
// than `max_turn_deg`: at most 20 degrees per edge is a polygon of 18 or more sides, which reads
// as round. A real crease has a face on at least one side; the aretes of a stone tool have
// concave scars between them and turn more where lines run parallel.
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

struct FacetStripeOptions {
  double reach_spacings = 64;    // the parallel neighbours are looked for within this x spacing
  double max_turn_deg = 20;      // the turn across a facet edge (planes fitted on either side)
  double parallel_deg = 20;      // how far from parallel a neighbouring line may run
  double min_fraction = 0.5;     // a line is a facet edge when this fraction of its points are
};

// Throws Error naming `function` for options out of range.
void validate(const FacetStripeOptions& o, const char* function);

// For each of `lines` (point indices into input, all lines of one type, in order along each
// line), whether it is a facet edge. `tree` is over input's positions. Parallel; the result does
// not depend on the thread count.
std::vector<bool> facet_stripes(const FeatureInput& input, const KdTree& tree, double spacing,
                                const std::vector<std::vector<std::uint32_t>>& lines,
                                const FacetStripeOptions& o = {});

}  // namespace cloudcurves
