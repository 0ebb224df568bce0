#include "end_trim.h"

#include <algorithm>
#include <unordered_set>

namespace cloudcurves::features_detail {

std::size_t trim_off_crease_ends(FeatureGraph& graph, const FeatureInput& input, const KdTree& tree, double spacing,
                                 const std::vector<float>& strength, const std::vector<std::uint32_t>& points,
                                 double sigma, const CrestOptions& crest, std::size_t max_points) {
  if (graph.edges.empty()) return 0;
  // Each free end's run inward along its branch, stopping short of the branch's other end (a
  // junction, or the other free end, whose own run starts there). The result does not depend on
  // the order: every run is tested on the graph as it was.
  std::vector<std::uint32_t> asked;
  std::vector<std::size_t> run_start{0};
  for (const GraphBranch& b : branches(graph)) {
    if (b.closed) continue;
    const std::size_t n = std::min(max_points, b.points.size() - 1);
    if (b.end_degree[0] == 1) {
      asked.insert(asked.end(), b.points.begin(), b.points.begin() + static_cast<std::ptrdiff_t>(n));
      run_start.push_back(asked.size());
    }
    if (b.end_degree[1] == 1) {
      asked.insert(asked.end(), b.points.rbegin(), b.points.rbegin() + static_cast<std::ptrdiff_t>(n));
      run_start.push_back(asked.size());
    }
  }
  std::vector<std::uint8_t> off;
  place_on_crease(input, tree, spacing, strength, points, sigma, asked, crest, nullptr, &off);
  // From each end inward while beside the crease: a run beside it all along goes whole (a spur
  // or a short line that never meets its crease).
  std::unordered_set<std::uint32_t> removed;
  for (std::size_t r = 0; r + 1 < run_start.size(); ++r)
    for (std::size_t k = run_start[r]; k < run_start[r + 1] && off[k] != 0; ++k) removed.insert(asked[k]);
  if (removed.empty()) return 0;
  graph.edges.erase(std::remove_if(graph.edges.begin(), graph.edges.end(),
                                   [&](const GraphEdge& e) { return removed.count(e[0]) || removed.count(e[1]); }),
                    graph.edges.end());
  return removed.size();
}

}  // namespace cloudcurves::features_detail
