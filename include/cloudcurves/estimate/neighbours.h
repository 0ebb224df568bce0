#pragma once
// The M nearest neighbours of every point as indices only (method.md B.1): the table that the
// estimation stages share. 4 bytes per neighbour, half of KdTree's knn_all, which also keeps the
// distances (at 1M points and M = 30 that is 120 MB instead of 240 MB).
#include <cloudcurves/core/progress.h>
#include <cloudcurves/index/kdtree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves {

struct NeighbourIndices {
  std::size_t k = 0;                   // neighbours per row
  std::vector<std::uint32_t> indices;  // size() * k; row i: point i's neighbours, nearest first
  std::vector<std::uint16_t> own;      // empty, or per row how many of its first entries the
                                       // estimates use (keep_own_sheet: those on the point's own
                                       // sheet, nearest first; the others follow them)
  std::size_t size() const { return k == 0 ? 0 : indices.size() / k; }
  const std::uint32_t* row(std::size_t i) const { return indices.data() + i * k; }
  std::size_t count(std::size_t i) const { return own.empty() ? k : own[i]; }
};

// The k nearest other points of every point of tree.cloud() (the point itself is left out; a
// duplicate of it is not), in the tree's order of equal distances. Parallel; the result does not
// depend on the thread count. Throws Error if k is 0 or k + 1 exceeds the number of points.
NeighbourIndices find_neighbours(const KdTree& tree, std::size_t k, const ProgressFn& progress = {});

// The table of find_neighbours(kept_tree, all.k) from `all`, the table over a whole cloud, where
// kept_tree is over some of its points (kept_tree's point w is the cloud's point kept[w]): a row
// none of whose neighbours was left out is that point's row among the kept points too (but for
// the order of neighbours at equal distances); only the others are queried. Parallel; the result
// does not depend on the thread count. Throws Error for a kept index outside the table.
NeighbourIndices neighbours_of_kept(const NeighbourIndices& all, const KdTree& kept_tree,
                                    const std::vector<std::uint32_t>& kept);

}  // namespace cloudcurves
