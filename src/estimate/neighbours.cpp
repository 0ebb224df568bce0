#include <cloudcurves/estimate/neighbours.h>

#include <cloudcurves/core/error.h>

#include <limits>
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

NeighbourIndices neighbours_of_kept(const NeighbourIndices& all, const KdTree& kept_tree,
                                    const std::vector<std::uint32_t>& kept) {
  const std::size_t m = kept.size(), k = all.k, n = all.size();
  if (kept_tree.size() != m)
    throw Error("neighbours_of_kept: " + std::to_string(m) + " kept points for a tree of " + std::to_string(kept_tree.size()));
  if (k + 1 > m)
    throw Error("neighbours_of_kept: k=" + std::to_string(k) + " needs at least " + std::to_string(k + 1) +
                " kept points, there are " + std::to_string(m));
  constexpr std::uint32_t gone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> working(n, gone);
  for (std::size_t w = 0; w < m; ++w) {
    if (kept[w] >= n) throw Error("neighbours_of_kept: kept point " + std::to_string(kept[w]) + " outside the table");
    working[kept[w]] = static_cast<std::uint32_t>(w);
  }
  NeighbourIndices out;
  out.k = k;
  core_detail::assign_large(out.indices, m * k, 0u);
  const auto& points = kept_tree.cloud().points;
#pragma omp parallel
  {
    estimate_detail::KnnQuery query(k);
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(m); ++s) {
      const auto w = static_cast<std::size_t>(s);
      const std::uint32_t* row = all.row(kept[w]);
      std::uint32_t* to = out.indices.data() + w * k;
      bool whole = true;
      for (std::size_t j = 0; j < k && whole; ++j) whole = (to[j] = working[row[j]]) != gone;
      if (!whole) query.row(kept_tree, points.data(), w, to);
    }
  }
  return out;
}

}  // namespace cloudcurves
