#include <cloudcurves/estimate/neighbours.h>

#include <cloudcurves/core/error.h>

#include <string>

#include "core/huge_pages.h"
#include "kernels.h"
#include "parallel_chunks.h"

namespace cloudcurves {

NeighbourIndices find_neighbours(const KdTree& tree, std::size_t k, const ProgressFn& progress) {
  const std::size_t n = tree.size();
  if (k == 0) throw Error("find_neighbours: k=0; at least one neighbour is needed");
  if (k + 1 > n)
    throw Error("find_neighbours: k=" + std::to_string(k) + " needs at least " + std::to_string(k + 1) +
                " points, the cloud has " + std::to_string(n));
  NeighbourIndices table;
  table.k = k;
  core_detail::assign_large(table.indices, n * k, 0u);
  const auto& points = tree.cloud().points;
  estimate_detail::for_chunks(n, progress, "neighbours", [&](std::size_t, std::size_t begin, std::size_t end) {
    estimate_detail::KnnQuery query(k);
    for (std::size_t i = begin; i < end; ++i) query.row(tree, points.data(), i, table.indices.data() + i * k);
  });
  return table;
}

}  // namespace cloudcurves
