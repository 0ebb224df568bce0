#pragma once
// Neighbourhoods that keep to the point's own sheet. The M = 30 nearest neighbours of a randomly
// sampled surface reach about 6.6 median spacings; on a wall or plate thinner than that they take
// in the face behind it, whose points tilt the PCA normal, bend the quadric and the cubic fit, and
// let the smoothing pull the two faces together. Along the normal the two faces are apart by an
// empty gap, which no single sheet has: a connected sheet's points, sorted by their height over
// the tangent plane, step by at most a hop between neighbours, whether the sheet is flat, curved or
// folded at a crease (the other face of a crease rises from the crease line continuously).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/neighbours.h>

#include <cstddef>
#include <vector>

namespace cloudcurves {

// For each point i with a finite normal: the heights h = (q - p) . n of its neighbours over the
// plane of the PCA normal n of its 10 nearest (which a face 4 spacings away does not reach), sorted
// with the point's own 0; the run around 0 in which no two consecutive heights are farther apart
// than the distance to its 6th nearest neighbour (about 3 median spacings on a random sample, 1.4
// on a grid) is its sheet. Where that leaves out some neighbours but keeps at least 10, row i is
// reordered (its sheet first, nearest first, then the rest) and neighbours.own[i] set to the
// sheet's count, and normals[i] becomes the PCA normal of the point and its sheet. Rows are left
// as they are where k < 10. Returns the number of rows cut. Parallel; the result does not depend
// on the thread count. Throws Error for arrays of different sizes.
std::size_t keep_own_sheet(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals, NeighbourIndices& neighbours,
                           const ProgressFn& progress = {});

}  // namespace cloudcurves
