#include <cloudcurves/estimate/orientation.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace cloudcurves {

namespace {

constexpr int kBuckets = 256;
constexpr std::uint16_t kNoBucket = kBuckets;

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

// Flips every normal of component `comp` (members listed in `members`).
void flip(std::vector<Vec3f>& normals, const std::vector<std::uint32_t>& members) {
  for (std::uint32_t i : members) normals[i] = -normals[i];
}

}  // namespace

OrientationReport orient_normals(const std::vector<Vec3f>& points, std::vector<Vec3f>& normals,
                                 const KeptNeighbours& graph, const OrientationOptions& options,
                                 const std::vector<Vec3f>* reference, const ProgressFn& progress) {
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

  // Prim's traversal with a bucket queue (costs quantised, LIFO within a bucket).
  constexpr std::uint32_t kNone = OrientationReport::kNone;
  std::vector<std::uint32_t>& component = out.component;
  component.assign(n, kNone);
  std::vector<std::uint16_t> best(n, kNoBucket);
  std::vector<std::uint32_t> parent(n, 0);
  std::array<std::vector<std::uint32_t>, kBuckets> buckets;
  int cursor = kBuckets;
  std::size_t visited = 0;
  auto finite = [&](std::uint32_t i) { return normals[i].allFinite(); };
  auto visit = [&](std::uint32_t i, std::uint32_t comp) {
    component[i] = comp;
    if ((++visited & 0xFFFF) == 0) report(progress, "orientation", 0.9 * static_cast<double>(visited) / n);
    const std::uint32_t* row = graph.row(i);
    for (std::size_t m = 0, count = graph.count(i); m < count; ++m) {
      const std::uint32_t j = row[m];
      if (component[j] != kNone || !finite(j)) continue;
      const int b = edge_bucket(points, normals, i, j);
      if (b >= best[j]) continue;
      best[j] = static_cast<std::uint16_t>(b);
      parent[j] = i;
      buckets[b].push_back(j);
      cursor = std::min(cursor, b);
    }
  };
  std::size_t components = 0;
  for (std::uint32_t s = 0; s < n; ++s) {
    if (component[s] != kNone || !finite(s)) continue;
    // A seed that points into visited territory (its neighbours did not list it) joins there.
    std::uint32_t comp = kNone;
    {
      int best_b = kBuckets;
      std::uint32_t via = 0;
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
      if (best_b < kBuckets) {
        comp = component[via];
        if (normals[s].dot(normals[via]) < 0) normals[s] = -normals[s];
      } else {
        comp = static_cast<std::uint32_t>(components++);
      }
    }
    visit(s, comp);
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
      visit(j, comp);
    }
  }
  out.components = components;
  std::vector<std::uint16_t>().swap(best);
  std::vector<std::uint32_t>().swap(parent);

  // One flip per component, decided by sums in point order (deterministic).
  std::vector<std::vector<std::uint32_t>> members(components);
  for (std::uint32_t i = 0; i < n; ++i)
    if (component[i] != kNone) members[component[i]].push_back(i);
  for (std::size_t c = 0; c < components; ++c) {
    const auto& list = members[c];
    Vec3d mean_normal = Vec3d::Zero();
    for (std::uint32_t i : list) mean_normal += normals[i].cast<double>();
    bool decided = false, flip_it = false;
    if (options.method == OrientationMethod::outward) {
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
    } else {
      long long votes = 0;
      for (std::uint32_t i : list) {
        const double f = normals[i].cast<double>().dot(options.viewpoint - points[i].cast<double>());
        votes += f > 0 ? 1 : (f < 0 ? -1 : 0);
      }
      decided = votes != 0;
      flip_it = votes < 0;
    }
    if (!decided) {
      ++out.ambiguous_components;
      int axis = 0;
      mean_normal.cwiseAbs().maxCoeff(&axis);
      flip_it = mean_normal(axis) < 0;
    }
    if (flip_it) flip(normals, list);
  }
  report(progress, "orientation", 1.0);
  return out;
}

}  // namespace cloudcurves
