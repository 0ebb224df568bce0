// Algorithm 1 of method.md B.6. Everything that does not depend on where lines already are is computed
// up front and in parallel: each feature point's slab, the clusters of every slab, and each
// point's successor (the strongest candidate of the next slab within r_p = s_p + d, eq. 5). The
// walk over the slabs that follows only keeps track of the line ends.
#include <cloudcurves/features/line_growing.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/index/kdtree.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>

namespace cloudcurves {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

void validate(const LineGrowingOptions& o, const char* function) {
  if (!(o.slice > 0) || !std::isfinite(o.slice))
    throw Error(std::string(function) + ": slice=" + format_number(o.slice) + " must be positive and finite");
  if (!(o.cluster_distance >= 0) || !std::isfinite(o.cluster_distance))
    throw Error(std::string(function) + ": cluster_distance=" + format_number(o.cluster_distance) + " must be >= 0");
  if (!(o.max_axis_angle_deg > 0 && o.max_axis_angle_deg <= 90))
    throw Error(std::string(function) + ": max_axis_angle_deg=" + format_number(o.max_axis_angle_deg) +
                " must be in (0, 90]");
}

// The feature points of one type as a cloud of their own, with its tree: every query then meets
// feature points only.
struct Candidates {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  std::vector<float> strength;  // |kappa|
  std::vector<Vec3f> direction;
  std::vector<float> reach;
  // Each candidate's candidates within max(linkage, r_p) (eq. 5), found once for every pass:
  // near[offsets[j] .. offsets[j + 1]) with their squared distances.
  std::vector<std::uint64_t> offsets;
  std::vector<std::uint32_t> near;
  std::vector<float> near_dist2;
};

Candidates make_candidates(const FeatureInput& input, const std::vector<std::uint32_t>& points) {
  Candidates c;
  c.cloud.points.reserve(points.size());
  for (std::uint32_t i : points) {
    if (i >= input.size)
      throw Error("grow_lines: feature point index " + std::to_string(i) + " outside the cloud (" +
                  std::to_string(input.size) + " points)");
    c.cloud.points.push_back(input.positions[i]);
    c.strength.push_back(std::abs(feature_curvature(input.k1[i], input.k2[i])));
    c.direction.push_back(line_direction(input, i));
    c.reach.push_back(input.reach[i]);
  }
  if (!points.empty()) c.tree = std::make_unique<KdTree>(c.cloud);
  return c;
}

void find_near(Candidates& c, double slice, double link) {
  const std::size_t n = c.cloud.size();
  c.offsets.assign(n + 1, 0);
  if (n == 0) return;
  // Per block of points, then concatenated in block order: deterministic for any thread count.
  constexpr std::size_t kBlock = 4096;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<std::uint32_t>> block_near(blocks);
  std::vector<std::vector<float>> block_dist2(blocks);
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < static_cast<std::int64_t>(blocks); ++b) {
      const std::size_t end = std::min(n, (static_cast<std::size_t>(b) + 1) * kBlock);
      for (std::size_t j = static_cast<std::size_t>(b) * kBlock; j < end; ++j) {
        c.tree->radius(c.cloud.points[j], static_cast<float>(std::max(link, c.reach[j] + slice)), found);
        for (const auto& f : found) {
          if (f.index == j) continue;
          block_near[b].push_back(f.index);
          block_dist2[b].push_back(f.dist2);
          ++count[j];
        }
      }
    }
  }
  for (std::size_t j = 0; j < n; ++j) c.offsets[j + 1] = c.offsets[j] + count[j];
  c.near.reserve(c.offsets[n]);
  c.near_dist2.reserve(c.offsets[n]);
  for (std::size_t b = 0; b < blocks; ++b) {
    c.near.insert(c.near.end(), block_near[b].begin(), block_near[b].end());
    c.near_dist2.insert(c.near_dist2.end(), block_dist2[b].begin(), block_dist2[b].end());
  }
}

FeatureGraph grow_pass(const Candidates& c, const std::vector<std::uint32_t>& points, const Vec3d& axis,
                       const LineGrowingOptions& o) {
  FeatureGraph out;
  const std::size_t n = c.cloud.size();
  if (n == 0) return out;
  const double d = o.slice;
  const double link = o.cluster_distance > 0 ? o.cluster_distance : d;
  const float cos_max = static_cast<float>(std::cos(o.max_axis_angle_deg * M_PI / 180));
  const Vec3f a = axis.cast<float>();

  // Slabs D_1 .. D_n along the axis.
  std::vector<double> coord(n);
  for (std::size_t j = 0; j < n; ++j) coord[j] = axis.dot(c.cloud.points[j].cast<double>());
  const double lo = *std::min_element(coord.begin(), coord.end());
  std::vector<std::int64_t> slab(n);
  for (std::size_t j = 0; j < n; ++j) slab[j] = static_cast<std::int64_t>(std::floor((coord[j] - lo) / d));

  // Clusters (single linkage within a slab) and successors, in parallel, from the lists of
  // candidates near each one.
  std::vector<std::vector<std::uint32_t>> linked(n);
  std::vector<std::uint32_t> next(n, kNone);
  const auto count = static_cast<std::int64_t>(n);
  const float link2 = static_cast<float>(link * link);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::int64_t j = 0; j < count; ++j) {
    const float reach2 = static_cast<float>((c.reach[j] + d) * (c.reach[j] + d));
    std::uint32_t best = kNone;
    for (std::uint64_t k = c.offsets[j]; k < c.offsets[j + 1]; ++k) {
      const std::uint32_t f = c.near[k];
      const float d2 = c.near_dist2[k];
      if (slab[f] == slab[j]) {
        if (d2 <= link2) linked[j].push_back(f);
      } else if (slab[f] == slab[j] + 1 && d2 <= reach2) {
        if (best == kNone || c.strength[f] > c.strength[best] || (c.strength[f] == c.strength[best] && f < best))
          best = f;
      }
    }
    // p' is the strongest candidate; the segment needs its line to run along the axis.
    if (best != kNone && std::abs(c.direction[best].dot(a)) >= cos_max) next[j] = best;
  }
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::uint32_t j = 0; j < n; ++j)
    for (std::uint32_t k : linked[j]) {
      const std::uint32_t rj = find(j), rk = find(k);
      if (rj != rk) parent[std::max(rj, rk)] = std::min(rj, rk);
    }

  // Slab by slab: clusters in order of their smallest member; members in index order.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    if (slab[x] != slab[y]) return slab[x] < slab[y];
    const std::uint32_t rx = find(x), ry = find(y);
    return rx != ry ? rx < ry : x < y;
  });
  std::vector<bool> end_point(n, false);
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin;
    const std::uint32_t root = find(order[begin]);
    while (end < n && slab[order[end]] == slab[order[begin]] && find(order[end]) == root) ++end;
    bool any = false;
    std::uint32_t strongest = order[begin];
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t j = order[k];
      any = any || end_point[j];
      if (c.strength[j] > c.strength[strongest]) strongest = j;
    }
    if (!any) end_point[strongest] = true;  // a cluster without a line end starts a line
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t j = order[k];
      if (!end_point[j] || next[j] == kNone) continue;
      out.edges.push_back({points[j], points[next[j]]});
      end_point[next[j]] = true;
    }
    begin = end;
  }
  normalise(out);
  return out;
}

Vec3d axis_vector(char name) {
  switch (name) {
    case 'x': return Vec3d::UnitX();
    case 'y': return Vec3d::UnitY();
    case 'z': return Vec3d::UnitZ();
  }
  throw Error(std::string("grow_lines: unknown axis '") + name + "' (expected letters of xyz)");
}

}  // namespace

FeatureGraph grow_along_axis(const FeatureInput& input, const std::vector<std::uint32_t>& points, const Vec3d& axis,
                             const LineGrowingOptions& options) {
  validate(input, "grow_along_axis");
  validate(options, "grow_along_axis");
  if (!axis.allFinite() || std::abs(axis.norm() - 1) > 1e-9)
    throw Error("grow_along_axis: the axis must be a unit vector");
  Candidates c = make_candidates(input, points);
  find_near(c, options.slice, options.cluster_distance > 0 ? options.cluster_distance : options.slice);
  return grow_pass(c, points, axis, options);
}

FeatureGraph grow_lines(const FeatureInput& input, const std::vector<std::uint32_t>& points, const std::string& axes,
                        const LineGrowingOptions& options) {
  validate(input, "grow_lines");
  validate(options, "grow_lines");
  if (axes.empty()) throw Error("grow_lines: no axis given (expected letters of xyz)");
  std::vector<Vec3d> directions;
  for (char name : axes) {
    const Vec3d a = axis_vector(name);
    if (std::find(directions.begin(), directions.end(), a) != directions.end())
      throw Error("grow_lines: axis '" + std::string(1, name) + "' given twice");
    directions.push_back(a);
    directions.push_back(-a);
  }
  Candidates c = make_candidates(input, points);
  find_near(c, options.slice, options.cluster_distance > 0 ? options.cluster_distance : options.slice);
  std::vector<FeatureGraph> passes(directions.size());
  // Each pass is itself parallel; passes run one after another so that nested parallelism stays
  // off and every pass is deterministic.
  for (std::size_t k = 0; k < directions.size(); ++k) passes[k] = grow_pass(c, points, directions[k], options);
  return merge(passes);
}

}  // namespace cloudcurves
