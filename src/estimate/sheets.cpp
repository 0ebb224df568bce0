#include <cloudcurves/estimate/sheets.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "kernels.h"
#include "parallel_chunks.h"

namespace cloudcurves {

namespace {

constexpr std::size_t kPlaneNeighbours = 10;  // the nearest, for the plane the heights are over
constexpr std::size_t kHopNeighbour = 6;      // the gap that parts two sheets: its distance
constexpr std::size_t kMinOwn = 10;           // a sheet with fewer is not cut off (fits need them)

// One point's test; `heights`, `in_sheet` and `copy` are scratch. Returns the sheet's count (k
// when nothing is cut) and, when cut, leaves row reordered.
std::size_t own_sheet(const Vec3f* P, std::size_t i, const Vec3f& normal, std::uint32_t* row, std::size_t k,
                      std::vector<std::pair<float, std::uint32_t>>& heights, std::vector<char>& in_sheet,
                      std::vector<std::uint32_t>& copy) {
  const Vec3f p = P[i];
  const float hop = (P[row[kHopNeighbour - 1]] - p).norm();
  // Fast path: no two sheets can be a hop apart along the normal if all heights lie within one.
  float lo = 0, hi = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const float h = (P[row[j]] - p).dot(normal);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  if (!(hi - lo >= hop)) return k;
  const Vec3f n = estimate_detail::pca_normal_at(P, i, row, kPlaneNeighbours);
  if (!n.allFinite()) return k;
  heights.clear();
  for (std::size_t j = 0; j < k; ++j) heights.emplace_back((P[row[j]] - p).dot(n), static_cast<std::uint32_t>(j));
  std::sort(heights.begin(), heights.end());
  // The point's own height 0 sits between the last negative and the first non-negative height.
  const std::size_t at = static_cast<std::size_t>(
      std::lower_bound(heights.begin(), heights.end(), std::make_pair(0.f, std::uint32_t{0})) - heights.begin());
  std::size_t first = at, last = at;  // the sheet is heights[first, last)
  float edge = 0;
  while (first > 0 && edge - heights[first - 1].first < hop) edge = heights[--first].first;
  edge = 0;
  while (last < k && heights[last].first - edge < hop) edge = heights[last++].first;
  const std::size_t own = last - first;
  if (own == k || own < kMinOwn) return k;
  // Reorder: the sheet's neighbours in their nearest-first order, then the others.
  in_sheet.assign(k, 0);
  for (std::size_t s = first; s < last; ++s) in_sheet[heights[s].second] = 1;
  copy.assign(row, row + k);
  std::size_t o = 0;
  for (char wanted : {1, 0})
    for (std::size_t j = 0; j < k; ++j)
      if (in_sheet[j] == wanted) row[o++] = copy[j];
  return own;
}

}  // namespace

std::size_t keep_own_sheet(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals, NeighbourIndices& neighbours,
                           const ProgressFn& progress) {
  const std::size_t n = points.size();
  if (normals.size() != n || neighbours.size() != n)
    throw Error("keep_own_sheet: " + std::to_string(n) + " points, " + std::to_string(normals.size()) +
                " normals and " + std::to_string(neighbours.size()) + " neighbour rows");
  const std::size_t k = neighbours.k;
  if (k < kMinOwn || n == 0) return 0;
  std::vector<std::uint16_t> own(n, static_cast<std::uint16_t>(k));
  std::vector<std::size_t> cuts(estimate_detail::chunk_count(n), 0);
  estimate_detail::for_chunks(n, progress, "sheets", [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    std::vector<std::pair<float, std::uint32_t>> heights;
    std::vector<char> in_sheet;
    std::vector<std::uint32_t> copy;
    heights.reserve(k);
    for (std::size_t i = begin; i < end; ++i) {
      if (!normals[i].allFinite()) continue;
      std::uint32_t* row = neighbours.indices.data() + i * k;
      const std::size_t count = own_sheet(points.data(), i, normals[i], row, k, heights, in_sheet, copy);
      if (count == k) continue;
      own[i] = static_cast<std::uint16_t>(count);
      normals[i] = estimate_detail::pca_normal_at(points.data(), i, row, count);
      ++cuts[chunk];
    }
  });
  std::size_t total = 0;
  for (std::size_t c : cuts) total += c;
  if (total > 0) neighbours.own = std::move(own);
  return total;
}

}  // namespace cloudcurves
