#include "end_trim.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

namespace cloudcurves::features_detail {

std::size_t trim_off_crease_ends(FeatureGraph& graph, const FeatureInput& input, const KdTree& tree, double spacing,
                                 const std::vector<float>& strength, const std::vector<std::uint32_t>& points,
                                 double sigma, const CrestOptions& crest, std::size_t max_points) {
  if (graph.edges.empty()) return 0;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> adj;
  for (const auto& e : graph.edges) {
    adj[e[0]].push_back(e[1]);
    adj[e[1]].push_back(e[0]);
  }
  // Each free end's run inward, in ascending order of the end (the result does not depend on
  // the order: every run is tested on the graph as it was).
  std::vector<std::uint32_t> ends;
  for (const auto& [v, next] : adj)
    if (next.size() == 1) ends.push_back(v);
  std::sort(ends.begin(), ends.end());
  std::vector<std::uint32_t> asked;
  std::vector<std::size_t> run_start{0};
  for (std::uint32_t end : ends) {
    asked.push_back(end);
    std::uint32_t prev = end, cur = adj[end][0];
    while (asked.size() - run_start.back() < max_points) {
      const auto& next = adj[cur];
      if (next.size() != 2) break;  // a junction, or the other free end: the run stops short of it
      asked.push_back(cur);
      const std::uint32_t step = next[0] == prev ? next[1] : next[0];
      prev = cur;
      cur = step;
    }
    run_start.push_back(asked.size());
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
