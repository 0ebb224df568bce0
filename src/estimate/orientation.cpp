#include <cloudcurves/estimate/orientation.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/input_order.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "visibility_vote.h"

namespace cloudcurves {

namespace {

constexpr int kBuckets = 256;
constexpr std::uint16_t kNoBucket = kBuckets;
constexpr std::uint32_t kNone = OrientationReport::kNone;

// Quantised cost of the edge (i, j): max(sin of the angle between the normal lines, |e . n_i|).
int edge_bucket(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals, std::uint32_t i, std::uint32_t j) {
  const Vec3f& ni = normals[i];
  const float c = ni.dot(normals[j]);
  const float s_normal = std::sqrt(std::max(0.f, 1.f - c * c));
  const Vec3f e = points[j] - points[i];
  const float len2 = e.squaredNorm();
  const float s_edge = len2 > 0 ? std::abs(e.dot(ni)) / std::sqrt(len2) : 0.f;
  const float key = std::min(1.f, std::max(s_normal, s_edge));
  return std::min(kBuckets - 1, static_cast<int>(key * (kBuckets - 0.001f)));
}

// Prim's traversal with a bucket queue (costs quantised, LIFO within a bucket). Edges dearer than
// max_bucket are never taken. Points that already have a component are sources: the traversal
// first grows out of them (in index order), and the points it reaches join their components.
// Then every point still unvisited starts a component of its own, numbered from `next`.
// Returns the next free component number.
std::uint32_t propagate(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals, const KeptNeighbours& graph,
                        std::vector<std::uint32_t>& component, int max_bucket, std::uint32_t next,
                        const ProgressFn& progress, double progress_from, double progress_span) {
  const std::size_t n = points.size();
  std::vector<std::uint16_t> best(n, kNoBucket);
  std::vector<std::uint32_t> parent(n, 0);
  std::array<std::vector<std::uint32_t>, kBuckets> buckets;
  int cursor = kBuckets;
  std::size_t visited = 0;
  auto finite = [&](std::uint32_t i) { return normals[i].allFinite(); };
  auto expand = [&](std::uint32_t i) {
    if ((++visited & 0xFFFF) == 0)
      report(progress, "orientation", progress_from + progress_span * static_cast<double>(visited) / n);
    const std::uint32_t* row = graph.row(i);
    for (std::size_t m = 0, count = graph.count(i); m < count; ++m) {
      const std::uint32_t j = row[m];
      if (component[j] != kNone || !finite(j)) continue;
      const int b = edge_bucket(points, normals, i, j);
      if (b > max_bucket || b >= best[j]) continue;
      best[j] = static_cast<std::uint16_t>(b);
      parent[j] = i;
      buckets[b].push_back(j);
      cursor = std::min(cursor, b);
    }
  };
  auto drain = [&] {
    while (cursor < kBuckets) {
      std::vector<std::uint32_t>& bucket = buckets[cursor];
      if (bucket.empty()) {
        ++cursor;
        continue;
      }
      const std::uint32_t j = bucket.back();
      bucket.pop_back();
      if (component[j] != kNone || best[j] != cursor) continue;  // stale entry
      if (normals[j].dot(normals[parent[j]]) < 0) normals[j] = -normals[j];
      component[j] = component[parent[j]];
      expand(j);
    }
  };
  std::vector<std::uint32_t> sources;
  for (std::uint32_t i = 0; i < n; ++i)
    if (component[i] != kNone) sources.push_back(i);
  for (std::uint32_t i : sources) expand(i);
  drain();
  for (std::uint32_t s = 0; s < n; ++s) {
    if (component[s] != kNone || !finite(s)) continue;
    // A seed that points into visited territory (its neighbours did not list it) joins there.
    int best_b = max_bucket + 1;
    std::uint32_t via = kNone;
    const std::uint32_t* row = graph.row(s);
    for (std::size_t m = 0, count = graph.count(s); m < count; ++m) {
      const std::uint32_t j = row[m];
      if (component[j] == kNone) continue;
      const int b = edge_bucket(points, normals, s, j);
      if (b < best_b) {
        best_b = b;
        via = j;
      }
    }
    if (via != kNone) {
      component[s] = component[via];
      if (normals[s].dot(normals[via]) < 0) normals[s] = -normals[s];
    } else {
      component[s] = next++;
    }
    expand(s);
    drain();
  }
  return next;
}

// Members of each component, in point order.
// Each component's points, listed in `order` (all stored indices), or in index order.
std::vector<std::vector<std::uint32_t>> members_of(const std::vector<std::uint32_t>& component, std::size_t count,
                                                   const std::vector<std::uint32_t>* order = nullptr) {
  std::vector<std::vector<std::uint32_t>> members(count);
  for (std::uint32_t s = 0; s < component.size(); ++s) {
    const std::uint32_t i = order ? (*order)[s] : s;
    if (component[i] != kNone) members[component[i]].push_back(i);
  }
  return members;
}

void flip(std::vector<Vec3f>& normals, const std::vector<std::uint32_t>& members) {
  for (std::uint32_t i : members) normals[i] = -normals[i];
}

// The sign of one consistently oriented component by the outward (flux) or viewpoint rule; an
// undecided component takes the sign that makes its mean normal's largest coordinate positive.
// Returns whether it was decided.
bool orient_component(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals,
                      const std::vector<std::uint32_t>& list, const OrientationOptions& options) {
  Vec3d mean_normal = Vec3d::Zero();
  for (std::uint32_t i : list) mean_normal += normals[i].cast<double>();
  bool decided = false, flip_it = false;
  if (options.method == OrientationMethod::viewpoint) {
    long long votes = 0;
    for (std::uint32_t i : list) {
      const double f = normals[i].cast<double>().dot(options.viewpoint - points[i].cast<double>());
      votes += f > 0 ? 1 : (f < 0 ? -1 : 0);
    }
    decided = votes != 0;
    flip_it = votes < 0;
  } else {
    Vec3d centroid = Vec3d::Zero();
    for (std::uint32_t i : list) centroid += points[i].cast<double>();
    centroid /= static_cast<double>(list.size());
    double flux = 0, flux_abs = 0, lever = 0;
    for (std::uint32_t i : list) {
      const Vec3d r = points[i].cast<double>() - centroid;
      const double f = normals[i].cast<double>().dot(r);
      flux += f;
      flux_abs += std::abs(f);
      lever += r.norm();
    }
    // Closed surfaces: flux = 3 x volume x density > 0 for outward normals; caps are positive on
    // their convex side. Flat and saddle-like patches give about zero: undecided.
    decided = std::abs(flux) > 0.1 * flux_abs && std::abs(flux) > 1e-3 * lever;
    flip_it = flux < 0;
  }
  if (!decided) {
    int axis = 0;
    mean_normal.cwiseAbs().maxCoeff(&axis);
    flip_it = mean_normal(axis) < 0;
  }
  if (flip_it) flip(normals, list);
  return decided;
}

// The rays' scale: twice the median distance from a point to its nearest kept neighbour (a ray
// through a hole of a random sampling passes that close to a point in all but a few per cent of
// crossings, and a noisy layer reads as one surface).
double ray_band(const std::vector<Vec3f>& points, const KeptNeighbours& graph, const std::vector<std::uint32_t>& order) {
  std::vector<float> nearest;
  const std::size_t n = points.size(), step = std::max<std::size_t>(1, n / 100000);
  for (std::size_t s = 0; s < n; s += step) {
    const std::uint32_t i = order[s];
    if (graph.count(i) > 0) nearest.push_back((points[graph.row(i)[0]] - points[i]).norm());
  }
  if (nearest.empty()) return 0;
  return 2.0 * static_cast<double>(upper_median(nearest));
}

// How many of a region's points vote: first 12, and one per 1000 points of a large region (at
// most 64); where those disagree at all, one per 200 (at most 256). Propagation over a noisy
// cloud can run a region across a thin wall's rim and turn a fifth of it the wrong way (CGAL's
// rotor and spool at 50k points with noise of 0.25% of the diagonal), and 12 voters then hold
// one or two of that part, too few for the rule below to see it as mixed.
int first_voters(std::size_t members) { return static_cast<int>(std::clamp<std::size_t>(members / 1000, 12, 64)); }
int closer_voters(std::size_t members) { return static_cast<int>(std::clamp<std::size_t>(members / 200, 12, 256)); }

// How many voters said out and how many in, each clearly.
struct Tally {
  int out = 0, in = 0;
};
Tally tally(const std::vector<estimate_detail::Voter>& voters) {
  Tally t;
  for (const estimate_detail::Voter& v : voters) {
    t.out += v.sign > 0;
    t.in += v.sign < 0;
  }
  return t;
}

// OrientationMethod::visibility: regions that propagation reaches without crossing a crease or a
// sheet, each voted in or out by rays; the rest oriented from the voted regions. Returns false
// (nothing changed but the propagation's consistent signs) when no region could be voted.
bool orient_by_visibility(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals, const KeptNeighbours& graph,
                          const KdTree& tree, OrientationReport& out, const ProgressFn& progress) {
  const std::size_t n = points.size();
  std::vector<std::uint32_t>& component = out.component;
  // Regions: no edge whose normals or elevation differ by more than about 15 degrees.
  const int region_bucket = static_cast<int>(0.26f * (kBuckets - 0.001f));
  const std::uint32_t regions = propagate(points, normals, graph, component, region_bucket, 0, progress, 0.0, 0.3);
  // Samples (the band's, each region's voters) are taken in input order: the same in any pose.
  const std::vector<std::uint32_t> order = in_input_order(tree.cloud());
  std::vector<std::vector<std::uint32_t>> members = members_of(component, regions, &order);

  estimate_detail::RayField field;
  field.tree = &tree;
  field.band = ray_band(points, graph, order);
  const Box3d box = bounding_box(tree.cloud());
  field.centre = 0.5 * (box.min + box.max);
  field.radius = 0.5 * box.diagonal();
  if (!(field.band > 0)) return false;
  // Regions too small to carry a reliable vote (crease bands, noise) take their sign from the
  // voted regions next to them instead.
  const std::size_t min_votable = std::max<std::size_t>(20, n / 20000);
  std::vector<int> vote(regions, 0);
  std::vector<std::vector<estimate_detail::Voter>> voters(regions);
  report(progress, "orientation", 0.3);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t r = 0; r < static_cast<std::int64_t>(regions); ++r) {
    if (members[r].size() < min_votable) continue;
    vote[r] = estimate_detail::visibility_vote(field, points, normals, members[r], first_voters(members[r].size()),
                                               &voters[r]);
    const Tally first = tally(voters[r]);
    const int closer = closer_voters(members[r].size());
    if (first.out > 0 && first.in > 0 && closer > static_cast<int>(voters[r].size()))
      vote[r] = estimate_detail::visibility_vote(field, points, normals, members[r], closer, &voters[r]);
  }
  report(progress, "orientation", 0.7);
  bool any = false;
  for (std::uint32_t r = 0; r < regions; ++r) {
    // A region whose own points disagree, at least two each way by a clear margin, is not one
    // consistent face: propagation went round a rim it should not have (the end of a wall
    // thinner than the neighbourhood), and a majority would turn the minority's part wrong. Its
    // clear voters then seed their own signs, and the traversal below grows them cheapest edge
    // first, so their fronts meet at the dearest edges, the creases. (Rays through a hole make
    // one stray voter, not two; and such regions alone do not stand for a vote: with nothing
    // voted clearly, an open scan still takes the outward rule.)
    const Tally says = tally(voters[r]);
    if (says.out >= 2 && says.in >= 2) {
      for (std::uint32_t i : members[r]) component[i] = kNone;
      for (const estimate_detail::Voter& v : voters[r]) {
        if (v.sign == 0) continue;
        component[v.point] = r;
        if (v.sign < 0) normals[v.point] = -normals[v.point];
      }
      ++out.mixed_regions;
      continue;
    }
    if (vote[r] == 0) {
      for (std::uint32_t i : members[r]) component[i] = kNone;
      continue;
    }
    any = true;
    if (vote[r] < 0) flip(normals, members[r]);
  }
  if (!any) return false;
  // Everything else joins the voted regions through the cheapest edges, creases included; what
  // cannot be reached (a separate small piece) falls back to the outward rule.
  const std::uint32_t next = propagate(points, normals, graph, component, kBuckets - 1, regions, progress, 0.7, 0.3);
  members = members_of(component, next);
  std::size_t used = 0;
  for (std::uint32_t r = 0; r < next; ++r) {
    if (members[r].empty()) continue;
    ++used;
    if (r >= regions && !orient_component(points, normals, members[r], OrientationOptions{OrientationMethod::outward}))
      ++out.ambiguous_components;
  }
  out.components = used;
  return true;
}

}  // namespace

OrientationReport orient_normals(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals,
                                 const KeptNeighbours& graph, const OrientationOptions& options,
                                 const std::vector<Vec3f>* reference, const ProgressFn& progress,
                                 const KdTree* tree) {
  const std::size_t n = points.size();
  if (normals.size() != n)
    throw Error("orient_normals: " + std::to_string(normals.size()) + " normals for " + std::to_string(n) + " points");
  OrientationReport out;
  report(progress, "orientation", 0.0);

  if (options.method == OrientationMethod::input_normals) {
    if (reference == nullptr || reference->size() != n)
      throw Error("orient_normals: method input_normals needs one reference normal per point, got " +
                  std::to_string(reference == nullptr ? 0 : reference->size()) + " for " + std::to_string(n) +
                  " points");
#pragma omp parallel for schedule(static) if (n > 65536)
    for (std::size_t i = 0; i < n; ++i)
      if (normals[i].dot((*reference)[i]) < 0) normals[i] = -normals[i];
    report(progress, "orientation", 1.0);
    return out;
  }
  if (graph.size() != n)
    throw Error("orient_normals: the graph has " + std::to_string(graph.size()) + " rows for " + std::to_string(n) +
                " points");
  if (options.method == OrientationMethod::viewpoint && !options.viewpoint.allFinite())
    throw Error("orient_normals: the viewpoint is not finite");
  if (tree != nullptr && tree->size() != n)
    throw Error("orient_normals: the tree has " + std::to_string(tree->size()) + " points for " + std::to_string(n) +
                " points");

  if (options.method == OrientationMethod::visibility && n > 0) {
    std::unique_ptr<Cloud> own_cloud;
    std::unique_ptr<KdTree> own_tree;
    if (tree == nullptr) {
      own_cloud = std::make_unique<Cloud>();
      own_cloud->points = points;
      own_tree = std::make_unique<KdTree>(*own_cloud);
      tree = own_tree.get();
    }
    out.component.assign(n, kNone);
    if (orient_by_visibility(points, normals, graph, *tree, out, progress)) {
      report(progress, "orientation", 1.0);
      return out;
    }
    out = OrientationReport{};  // nothing voted (an open scan): the outward rule below
  }

  out.component.assign(n, kNone);
  out.components = propagate(points, normals, graph, out.component, kBuckets - 1, 0, progress, 0.0, 0.9);
  const std::vector<std::vector<std::uint32_t>> members = members_of(out.component, out.components);
  OrientationOptions rule = options;
  if (rule.method == OrientationMethod::visibility) rule.method = OrientationMethod::outward;
  for (const auto& list : members)
    if (!orient_component(points, normals, list, rule)) ++out.ambiguous_components;
  report(progress, "orientation", 1.0);
  return out;
}

}  // namespace cloudcurves
