#pragma once
// Neighbour selection by the angle criterion (Linsen 2001, method.md B.2): of a point's M nearest
// neighbours, keep those that surround it, so that fits and smoothing are not pulled to one side
// where the sampling is uneven. The kept neighbours are stored in compressed rows (CSR).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/neighbours.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves {

struct KeptNeighbours {
  std::vector<std::uint64_t> offsets;  // size() + 1 entries; offsets[0] = 0
  std::vector<std::uint32_t> indices;  // point i keeps indices[offsets[i] .. offsets[i + 1]), nearest first
  std::vector<float> spacing;          // s_p of method.md B.2/B.6: distance from point i to its farthest
                                       // kept neighbour (cloud units); 0 when none is kept
  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t count(std::size_t i) const { return static_cast<std::size_t>(offsets[i + 1] - offsets[i]); }
  const std::uint32_t* row(std::size_t i) const { return indices.data() + offsets[i]; }
};

// For each point p with unit normal n: project its neighbours q (row i of `neighbours`, nearest
// first) onto the tangent plane, t = (q - p) - ((q - p) . n) n, and walk them from nearest to
// farthest, keeping q when the angle between t and every kept t is at least angle_deg.
// Neighbours with t = 0 (duplicates of p, or straight above it) have no direction and are never
// kept; so the nearest neighbour with a direction is always kept. angle_deg = 0 keeps every
// neighbour with a direction. At most floor(360 / angle_deg) are kept (35 degrees: 10). A point
// whose normal is NaN keeps none. Parallel; the result does not depend on the thread count.
// Throws Error for angle_deg outside [0, 180) or arrays of different sizes.
KeptNeighbours select_neighbours(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                                 const NeighbourIndices& neighbours, double angle_deg,
                                 const ProgressFn& progress = {});

}  // namespace cloudcurves
