#include <cloudcurves/features/line_closing.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/spline/fit.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace cloudcurves {

namespace {

void validate(const LineClosingOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw Error(std::string("close_open_ends: ") + name + "=" + std::to_string(v) + " must be positive and finite");
  };
  positive(o.step, "step");
  positive(o.max_length, "max_length");
  positive(o.slice, "slice");
  positive(o.off_cloud, "off_cloud");
  if (o.tail_points < 3) throw Error("close_open_ends: tail_points=" + std::to_string(o.tail_points) + " must be >= 3");
}

using AdjacencyMap = std::unordered_map<std::uint32_t, std::vector<std::uint32_t>>;

// The points of the branch that starts at free end v, walking inward, at most `limit` of them.
std::vector<std::uint32_t> branch_from(const AdjacencyMap& adj, std::uint32_t v, std::size_t limit) {
  std::vector<std::uint32_t> path{v};
  std::uint32_t prev = v, cur = v;
  while (path.size() < limit) {
    const auto& next = adj.at(cur);
    if (cur != v && next.size() != 2) break;
    std::uint32_t step = next[0] == prev && next.size() > 1 ? next[1] : next[0];
    if (step == prev && cur != v) break;
    prev = cur;
    cur = step;
    path.push_back(cur);
    if (cur == v) break;  // a loop
  }
  return path;
}

}  // namespace

ClosingResult close_open_ends(FeatureGraph& graph, const FeatureInput& input, const KdTree& tree,
                              const LineClosingOptions& options) {
  validate(input, "close_open_ends");
  validate(options);
  ClosingResult result;
  if (graph.edges.empty()) return result;
  AdjacencyMap adj;
  for (const auto& e : graph.edges) {
    adj[e[0]].push_back(e[1]);
    adj[e[1]].push_back(e[0]);
  }
  std::vector<std::uint32_t> ends;
  for (const auto& [v, next] : adj)
    if (next.size() == 1) ends.push_back(v);
  std::sort(ends.begin(), ends.end());

  // The lines' points, to find what an extension reaches.
  Cloud vertex_cloud;
  std::vector<std::uint32_t> vertex_index;
  for (const auto& [v, next] : adj) vertex_index.push_back(v);
  std::sort(vertex_index.begin(), vertex_index.end());
  for (std::uint32_t v : vertex_index) vertex_cloud.points.push_back(input.positions[v]);
  const KdTree vertices(vertex_cloud);

  std::vector<GraphEdge> added;
  std::vector<Neighbour> found;
  std::unordered_map<std::uint32_t, int> degree;  // as extensions join, free ends stop being free
  for (const auto& [v, next] : adj) degree[v] = static_cast<int>(next.size());
  for (std::uint32_t end : ends) {
    if (degree[end] != 1) continue;  // another end's extension joined it: already closed
    const std::vector<std::uint32_t> branch = branch_from(adj, end, 4096);
    if (branch.size() < 3) {
      ++result.open;
      continue;
    }
    // The line's own points near this end do not count as "another line": those within 3 r of
    // the end along the line.
    std::unordered_set<std::uint32_t> own;
    double along = 0;
    const double r_end = input.reach[end] + options.slice;
    for (std::size_t k = 0; k < branch.size(); ++k) {
      if (k > 0) along += (input.positions[branch[k]] - input.positions[branch[k - 1]]).cast<double>().norm();
      if (along > 3 * r_end + options.max_length * 0.25) break;
      own.insert(branch[k]);
    }
    // The tail, oldest first, ending at the free end.
    std::vector<Vec3d> tail;
    const std::size_t take = std::min<std::size_t>(branch.size(), static_cast<std::size_t>(options.tail_points));
    for (std::size_t k = take; k-- > 0;) tail.push_back(input.positions[branch[k]].cast<double>());
    std::vector<std::uint32_t> extension;
    std::unordered_set<std::uint32_t> visited(own.begin(), own.end());
    std::uint32_t current = end, joined = 0xFFFFFFFFu;
    double extended = 0, weak = 0;
    while (extended < options.max_length) {
      // The direction the end runs in, from a cubic Bezier fitted to the tail (least squares, ends
      // interpolated): the secant over its last 40%, which a zigzag of the last point or two (the
      // raw lines step between neighbouring points) cannot turn around as it can the derivative.
      Vec3d direction;
      try {
        const CurveFit fit = fit_curve(tail, std::min<std::size_t>(4, tail.size()), 3);
        const BSplineCurve& b = fit.curve;
        direction = evaluate(b, b.end()) - evaluate(b, b.start() + 0.6 * (b.end() - b.start()));
      } catch (const Error&) {
        break;  // repeated points: no tangent
      }
      if (!(direction.norm() > 0)) break;
      direction.normalize();
      const Vec3d target = tail.back() + options.step * direction;
      // Snap: the nearest cloud point joins the line (method.md B.7.1); the pen that the next tangent
      // is taken from moves to the target's foot on the local plane instead, so that the
      // sideways offset of the nearest sample (up to half a spacing) does not steer the extension.
      std::uint32_t near[12];
      float near_d2[12];
      const std::size_t k = tree.knn(target.cast<float>(), 12, near, near_d2);
      if (k == 0 || std::sqrt(near_d2[0]) > options.off_cloud) break;  // off the cloud
      const std::uint32_t index = near[0];
      if (visited.count(index)) break;  // stuck
      if (options.min_curvature > 0) {
        const float kappa = feature_curvature(input.k1[index], input.k2[index]);
        weak = kappa * static_cast<float>(options.sign) >= options.min_curvature ? 0.0 : weak + options.step;
        if (weak > options.max_weak) break;  // out over a face, off any crease
      }
      Vec3d pen = target;
      const LocalPlane plane = fit_local_plane(input.positions, near, k);
      if (!plane.fit.degenerate) pen = target - (target - plane.centroid).dot(plane.fit.normal) * plane.fit.normal;
      visited.insert(index);
      extension.push_back(index);
      extended += (input.positions[index] - input.positions[current]).cast<double>().norm();
      current = index;
      tail.push_back(pen);
      if (tail.size() > static_cast<std::size_t>(options.tail_points)) tail.erase(tail.begin());
      // Does the sphere of eq. 5 around the new point reach another line? Join its nearest point,
      // or, when a free end of another line lies within twice the radius, that end: two ends
      // facing each other across a gap then join each other instead of leaving a stub.
      const double r = input.reach[index] + options.slice;
      vertices.radius(input.positions[index], static_cast<float>(2 * r), found);
      std::uint32_t nearest_point = 0xFFFFFFFFu, nearest_end = 0xFFFFFFFFu;
      for (const auto& f : found) {
        const std::uint32_t v = vertex_index[f.index];
        if (own.count(v)) continue;
        if (nearest_point == 0xFFFFFFFFu && f.dist2 <= r * r) nearest_point = v;
        if (nearest_end == 0xFFFFFFFFu && degree[v] == 1) nearest_end = v;
      }
      if (nearest_point != 0xFFFFFFFFu) joined = nearest_end != 0xFFFFFFFFu ? nearest_end : nearest_point;
      if (joined != 0xFFFFFFFFu) break;
    }
    if (joined == 0xFFFFFFFFu) {
      ++result.open;
      continue;
    }
    ++result.closed;
    std::uint32_t prev = end;
    for (std::uint32_t v : extension) {
      added.push_back({prev, v});
      prev = v;
    }
    added.push_back({prev, joined});
    degree[end] += 1;
    degree[joined] += 1;
  }
  graph.edges.insert(graph.edges.end(), added.begin(), added.end());
  normalise(graph);
  return result;
}

}  // namespace cloudcurves
