#pragma once
// Lines drawn twice. Growing can leave two parallel crest chains a few spacings apart along one
// rounded crease (the thinning merges paths closer than its radius only where they join), and
// the placement then moves both onto the crease: two lines on top of each other. A line that lies
// within a spacing of a longer line of its type along nearly its whole length is the same crease
// and goes. Internal to the features module.
#include <cloudcurves/core/cloud.h>

#include <vector>

namespace cloudcurves::features_detail {

// For each polyline, whether it is a duplicate: at least `min_fraction` of its length within
// `radius` of the polylines kept before it, taken longest first (ties: the lower index first),
// so of two copies the longer stays. Deterministic.
std::vector<bool> duplicate_lines(const std::vector<std::vector<Vec3d>>& polylines, double radius,
                                  double min_fraction);

}  // namespace cloudcurves::features_detail
