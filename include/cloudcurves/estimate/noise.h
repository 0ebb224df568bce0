#pragma once
// How noisy a scan is, relative to its own sampling: the typical distance of the points from a
// smooth surface through their neighbourhood, in spacings. A clean sampling gives about 0 (a
// crease or a corner only where it is), a scanner's noise of one spacing about 1. Smoothing (method.md B.3) is for
// noise, and blurs every crease by a few spacings, so the pipeline smooths only as much as this
// asks for.
#include <cloudcurves/estimate/neighbours.h>

#include <vector>

namespace cloudcurves {

// The median, over every stride-th point of `order` (about 20,000 of them; `order` lists stored
// indices, in_input_order of the cloud so that the sample does not follow the tree's reordering;
// empty: index order), of the RMS residual of a
// quadric height field fitted over the PCA plane of the point and its first min(16, k)
// neighbours (6 degrees of freedom removed), divided by `spacing`: curvature is fitted away,
// noise is not.
// 0 for an empty table. Deterministic. Throws Error for a spacing that is not positive.
double noise_ratio(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours, double spacing,
                   const std::vector<std::uint32_t>& order = {});

// The smoothing iterations the noise asks for: none on a clean scan, the paper's 5 from a noise
// of about 0.4 spacings up: round(12 x ratio), at most 5 (the noisy stone tool of the tests, 0.17,
// gets 2: more blurs its shallow aretes more than it calms the noise).
int smoothing_for_noise(double ratio);

}  // namespace cloudcurves
