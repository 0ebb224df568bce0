#include <cloudcurves/features/feature_graph.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <unordered_map>
#include <utility>

namespace cloudcurves {

namespace {

// Adjacency lists in CSR form over the vertices that occur in the graph.
struct Adjacency {
  std::vector<std::uint32_t> offsets, targets;
  explicit Adjacency(const FeatureGraph& g, std::size_t size) {
    offsets.assign(size + 1, 0);
    for (const auto& e : g.edges) {
      ++offsets[e[0] + 1];
      ++offsets[e[1] + 1];
    }
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    targets.resize(offsets.back());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (const auto& e : g.edges) {
      targets[fill[e[0]]++] = e[1];
      targets[fill[e[1]]++] = e[0];
    }
  }
  std::uint32_t degree(std::uint32_t v) const { return offsets[v + 1] - offsets[v]; }
};

std::size_t vertex_bound(const FeatureGraph& g) {
  std::uint32_t m = 0;
  for (const auto& e : g.edges) m = std::max(m, e[1]);
  return g.edges.empty() ? 0 : static_cast<std::size_t>(m) + 1;
}

double edge_length(const std::vector<Vec3f>& positions, std::uint32_t a, std::uint32_t b) {
  return (positions[a] - positions[b]).cast<double>().norm();
}

}  // namespace

void normalise(FeatureGraph& graph) {
  auto& e = graph.edges;
  for (auto& edge : e)
    if (edge[0] > edge[1]) std::swap(edge[0], edge[1]);
  e.erase(std::remove_if(e.begin(), e.end(), [](const GraphEdge& x) { return x[0] == x[1]; }), e.end());
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
}

FeatureGraph merge(const std::vector<FeatureGraph>& graphs) {
  FeatureGraph out;
  for (const auto& g : graphs) out.edges.insert(out.edges.end(), g.edges.begin(), g.edges.end());
  normalise(out);
  return out;
}

std::vector<std::uint32_t> degrees(const FeatureGraph& graph, std::size_t size) {
  std::vector<std::uint32_t> d(std::max(size, vertex_bound(graph)), 0);
  for (const auto& e : graph.edges) {
    ++d[e[0]];
    ++d[e[1]];
  }
  return d;
}

FeatureGraph thin(const FeatureGraph& graph, const std::vector<Vec3f>& positions, const std::vector<float>& strength,
                  const std::vector<Vec3f>& direction, double radius, double along, double min_cycle) {
  // The graph's vertices, strongest first.
  std::vector<std::uint32_t> vertices;
  for (const auto& e : graph.edges) vertices.insert(vertices.end(), {e[0], e[1]});
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<std::uint32_t> order = vertices;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return strength[a] != strength[b] ? strength[a] > strength[b] : a < b;
  });
  // Non-maximum suppression on a hash grid of cell `radius`.
  const double cell = radius > 0 ? radius : 1;
  auto key = [&](const Vec3f& p, int dx, int dy, int dz) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(p.z() / cell)) + dz;
    return (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> kept_cells;
  std::unordered_map<std::uint32_t, std::uint32_t> representative;
  const double r2 = radius * radius;
  for (std::uint32_t v : order) {
    std::uint32_t best = v;
    double best_d2 = r2;
    if (radius > 0) {
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = kept_cells.find(key(positions[v], dx, dy, dz));
            if (it == kept_cells.end()) continue;
            for (std::uint32_t k : it->second) {
              const Vec3d offset = (positions[k] - positions[v]).cast<double>();
              if (std::abs(offset.dot(direction[v].cast<double>())) > along) continue;  // further along
              const double d2 = offset.squaredNorm();
              if (d2 <= best_d2 && (best == v || d2 < best_d2)) {
                best = k;
                best_d2 = d2;
              }
            }
          }
    }
    representative[v] = best;
    if (best == v) kept_cells[key(positions[v], 0, 0, 0)].push_back(v);
  }
  FeatureGraph g;
  for (const auto& e : graph.edges) g.edges.push_back({representative[e[0]], representative[e[1]]});
  normalise(g);
  if (!(min_cycle > 0)) return g;

  // Remove edges closing short cycles, weakest first: an edge (a, b) goes when a path from a to b
  // shorter than min_cycle - |ab| exists without it.
  std::vector<std::size_t> by_strength(g.edges.size());
  std::iota(by_strength.begin(), by_strength.end(), 0);
  auto weight = [&](const GraphEdge& e) { return std::min(strength[e[0]], strength[e[1]]); };
  std::sort(by_strength.begin(), by_strength.end(), [&](std::size_t x, std::size_t y) {
    const float wx = weight(g.edges[x]), wy = weight(g.edges[y]);
    return wx != wy ? wx < wy : x < y;
  });
  std::unordered_map<std::uint32_t, std::vector<std::pair<std::uint32_t, std::size_t>>> adjacency;
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    adjacency[g.edges[i][0]].push_back({g.edges[i][1], i});
    adjacency[g.edges[i][1]].push_back({g.edges[i][0], i});
  }
  std::vector<bool> removed(g.edges.size(), false);
  for (std::size_t i : by_strength) {
    const auto [a, b] = g.edges[i];
    const double budget = min_cycle - edge_length(positions, a, b);
    if (budget <= 0) continue;
    // Dijkstra from a, bounded by the budget, without edge i.
    std::unordered_map<std::uint32_t, double> dist{{a, 0.0}};
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    queue.push({0.0, a});
    bool found = false;
    while (!queue.empty() && !found) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > dist[v]) continue;
      for (const auto& [w, edge] : adjacency[v]) {
        if (edge == i || removed[edge]) continue;
        const double nd = d + edge_length(positions, v, w);
        if (nd >= budget) continue;
        if (w == b) {
          found = true;
          break;
        }
        const auto it = dist.find(w);
        if (it == dist.end() || nd < it->second) {
          dist[w] = nd;
          queue.push({nd, w});
        }
      }
    }
    if (found) removed[i] = true;
  }
  FeatureGraph out;
  for (std::size_t i = 0; i < g.edges.size(); ++i)
    if (!removed[i]) out.edges.push_back(g.edges[i]);
  return out;
}

double GraphBranch::length(const std::vector<Vec3f>& positions) const {
  double s = 0;
  for (std::size_t k = 1; k < points.size(); ++k) s += edge_length(positions, points[k - 1], points[k]);
  return s;
}

std::vector<GraphBranch> branches(const FeatureGraph& graph) {
  const std::size_t n = vertex_bound(graph);
  const Adjacency adj(graph, n);
  // Edge ids per adjacency slot, to mark edges used.
  std::unordered_map<std::uint64_t, std::size_t> edge_id;
  for (std::size_t i = 0; i < graph.edges.size(); ++i)
    edge_id[(std::uint64_t(graph.edges[i][0]) << 32) | graph.edges[i][1]] = i;
  auto id_of = [&](std::uint32_t a, std::uint32_t b) {
    if (a > b) std::swap(a, b);
    return edge_id.at((std::uint64_t(a) << 32) | b);
  };
  std::vector<bool> used(graph.edges.size(), false);
  std::vector<GraphBranch> out;
  auto walk = [&](std::uint32_t start, std::uint32_t next) {
    GraphBranch b;
    b.points = {start};
    std::uint32_t prev = start, cur = next;
    used[id_of(start, next)] = true;
    while (true) {
      b.points.push_back(cur);
      if (adj.degree(cur) != 2 || cur == start) break;
      const std::uint32_t* t = adj.targets.data() + adj.offsets[cur];
      const std::uint32_t nxt = t[0] == prev ? t[1] : t[0];
      const std::size_t id = id_of(cur, nxt);
      if (used[id]) break;
      used[id] = true;
      prev = cur;
      cur = nxt;
    }
    b.end_degree[0] = static_cast<int>(adj.degree(b.points.front()));
    b.end_degree[1] = static_cast<int>(adj.degree(b.points.back()));
    return b;
  };
  // Branches from every vertex of degree != 2, in edge order.
  for (std::size_t i = 0; i < graph.edges.size(); ++i) {
    if (used[i]) continue;
    const auto [a, b] = graph.edges[i];
    if (adj.degree(a) != 2) {
      out.push_back(walk(a, b));
    } else if (adj.degree(b) != 2) {
      GraphBranch br = walk(b, a);
      out.push_back(std::move(br));
    }
  }
  // What is left are loops of degree-2 vertices.
  for (std::size_t i = 0; i < graph.edges.size(); ++i) {
    if (used[i]) continue;
    GraphBranch b = walk(graph.edges[i][0], graph.edges[i][1]);
    b.closed = b.points.front() == b.points.back();
    out.push_back(std::move(b));
  }
  return out;
}

void merge_close_junctions(FeatureGraph& graph, const std::vector<Vec3f>& positions,
                           const std::vector<float>& strength, double max_length) {
  for (int round = 0; round < 64 && max_length > 0; ++round) {
    const std::vector<GraphBranch> all = branches(graph);
    std::unordered_map<std::uint32_t, std::uint32_t> target;
    for (const auto& b : all) {
      if (b.closed || b.end_degree[0] < 3 || b.end_degree[1] < 3 || b.length(positions) >= max_length) continue;
      bool touched = false;
      for (std::uint32_t v : b.points) touched = touched || target.count(v);
      if (touched) continue;  // one contraction per vertex and round
      std::uint32_t best = b.points.front();
      for (std::uint32_t v : b.points)
        if (strength[v] > strength[best] || (strength[v] == strength[best] && v < best)) best = v;
      for (std::uint32_t v : b.points) target[v] = best;
    }
    if (target.empty()) return;
    for (auto& e : graph.edges)
      for (auto& v : e) {
        const auto it = target.find(v);
        if (it != target.end()) v = it->second;
      }
    normalise(graph);
  }
}

void prune(FeatureGraph& graph, const std::vector<Vec3f>& positions, const PruneOptions& o,
           const std::vector<float>* strength) {
  // Short branches hanging off junctions, until none is left. Dropping both a line's own short
  // end and the spur beside it would leave a new free end, and the next round would eat the line
  // spur by spur (a noisy crease with short side branches went whole that way), so a junction
  // keeps two branches: where all but one are short, the longest of those stays.
  for (int round = 0; round < 64 && o.min_branch > 0; ++round) {
    const std::vector<GraphBranch> all = branches(graph);
    std::unordered_map<std::uint32_t, int> degree;
    for (const auto& e : graph.edges) {
      ++degree[e[0]];
      ++degree[e[1]];
    }
    std::unordered_map<std::uint32_t, std::vector<std::pair<double, std::size_t>>> spurs;  // short, by junction
    for (std::size_t i = 0; i < all.size(); ++i) {
      const GraphBranch& b = all[i];
      const bool spur = (b.end_degree[0] == 1 && b.end_degree[1] >= 3) || (b.end_degree[1] == 1 && b.end_degree[0] >= 3);
      if (!spur) continue;
      const double l = b.length(positions);
      if (l < o.min_branch) spurs[b.end_degree[0] == 1 ? b.points.back() : b.points.front()].emplace_back(-l, i);
    }
    std::vector<GraphEdge> drop;
    for (auto& [junction, short_spurs] : spurs) {
      std::sort(short_spurs.begin(), short_spurs.end());  // longest first; ties by index
      const int others = degree[junction] - static_cast<int>(short_spurs.size());
      const std::size_t keep = static_cast<std::size_t>(std::max(0, 2 - others));
      for (std::size_t s = keep; s < short_spurs.size(); ++s) {
        const GraphBranch& b = all[short_spurs[s].second];
        for (std::size_t k = 1; k < b.points.size(); ++k)
          drop.push_back({std::min(b.points[k - 1], b.points[k]), std::max(b.points[k - 1], b.points[k])});
      }
    }
    if (drop.empty()) break;
    std::sort(drop.begin(), drop.end());
    FeatureGraph kept;
    for (const auto& e : graph.edges)
      if (!std::binary_search(drop.begin(), drop.end(), e)) kept.edges.push_back(e);
    graph = std::move(kept);
  }
  if (!(o.min_line > 0) || graph.edges.empty()) return;
  // Connected components by union-find over the edges; drop the short ones.
  const std::size_t n = vertex_bound(graph);
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : graph.edges) {
    const std::uint32_t a = find(e[0]), b = find(e[1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::unordered_map<std::uint32_t, double> length, sum, count;
  for (const auto& e : graph.edges) {
    const std::uint32_t root = find(e[0]);
    length[root] += edge_length(positions, e[0], e[1]);
    if (strength) {
      sum[root] += std::abs((*strength)[e[0]]) + std::abs((*strength)[e[1]]);
      count[root] += 2;
    }
  }
  auto kept_component = [&](std::uint32_t root) {
    const double l = length[root];
    if (l >= o.min_line) return true;
    return strength && o.strong > 0 && l >= o.min_strong_line && sum[root] >= o.strong * count[root];
  };
  FeatureGraph kept;
  for (const auto& e : graph.edges)
    if (kept_component(find(e[0]))) kept.edges.push_back(e);
  graph = std::move(kept);
}

}  // namespace cloudcurves
