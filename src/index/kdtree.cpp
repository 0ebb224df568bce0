#include <cloudcurves/index/kdtree.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/input_order.h>
#include <cloudcurves/core/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <nanoflann.hpp>
#include <limits>
#include <numeric>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cloudcurves {

namespace {

// nanoflann's dataset interface over a vector of points; holds a pointer, never a copy.
struct PointsAdaptor {
  const std::vector<Vec3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, int dim) const { return (*points)[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor, float, std::uint32_t>,
                                                 PointsAdaptor, 3, std::uint32_t>;

template <class T>
void permute(std::vector<T>& values, const std::vector<std::uint32_t>& order) {
  if (values.empty()) return;
  std::vector<T> out(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = values[order[i]];
  values.swap(out);
}

}  // namespace

struct KdTree::Impl {
  PointsAdaptor adaptor;
  Tree tree;
  Impl(const std::vector<Vec3f>& points, int leaf_size)
      : adaptor{&points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size))) {}
};

KdTree::KdTree(const Cloud& cloud, const KdTreeOptions& options) : cloud_(&cloud) {
  if (cloud.empty()) throw Error("KdTree: the cloud is empty");
  if (options.leaf_size < 1 || options.leaf_size > 4096)
    throw Error("KdTree: leaf_size=" + std::to_string(options.leaf_size) + " is outside 1..4096");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite()) throw Error("KdTree: point " + std::to_string(i) + " is not finite");
  impl_ = std::make_unique<Impl>(cloud.points, options.leaf_size);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return cloud_->size(); }

std::size_t KdTree::knn(const Vec3f& query, std::size_t k, std::uint32_t* indices, float* dist2) const {
  k = std::min(k, size());
  if (k == 0) return 0;
  nanoflann::KNNResultSet<float, std::uint32_t, std::size_t> result(k);
  result.init(indices, dist2);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  return result.size();
}

std::vector<Neighbour> KdTree::knn(const Vec3f& query, std::size_t k) const {
  k = std::min(k, size());
  std::vector<std::uint32_t> idx(k);
  std::vector<float> d2(k);
  const std::size_t found = knn(query, k, idx.data(), d2.data());
  std::vector<Neighbour> out(found);
  for (std::size_t i = 0; i < found; ++i) out[i] = {idx[i], d2[i]};
  return out;
}

void KdTree::radius_unordered(const Vec3f& query, float radius, std::vector<Neighbour>& out) const {
  if (!(radius >= 0)) throw Error("KdTree::radius: radius=" + format_number(radius) + " must be >= 0");
  thread_local std::vector<std::pair<std::uint32_t, float>> matches;  // reused: no allocation per query
  matches.clear();
  nanoflann::SearchParams params;
  params.sorted = false;
  impl_->tree.radiusSearch(query.data(), radius * radius, matches, params);
  out.resize(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i) out[i] = {matches[i].first, matches[i].second};
}

void KdTree::radius(const Vec3f& query, float radius, std::vector<Neighbour>& out) const {
  radius_unordered(query, radius, out);
  // One sort, with ties by index so that results are unique (nanoflann's own is not stable).
  std::sort(out.begin(), out.end(), [](const Neighbour& a, const Neighbour& b) {
    return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
  });
}

std::vector<Neighbour> KdTree::radius(const Vec3f& query, float r) const {
  std::vector<Neighbour> out;
  radius(query, r, out);
  return out;
}

std::size_t KdTree::memory_bytes() const {
  return impl_->tree.usedMemory(impl_->tree);
}

KdTree index_cloud(Cloud& cloud, const KdTreeOptions& options) {
  cloud.validate();  // every array is permuted with the points: they must agree in size
  KdTree tree(cloud, options);
  // The tree's index array lists the points leaf by leaf; storing the points in that order
  // makes the array the identity and neighbours adjacent in memory.
  std::vector<std::uint32_t>& order = tree.impl_->tree.vAcc;
  permute(cloud.points, order);
  permute(cloud.normals, order);
  permute(cloud.colours, order);
  for (auto& f : cloud.fields) permute(f.values, order);
  if (cloud.input_order.empty()) {
    cloud.input_order = order;
  } else {
    permute(cloud.input_order, order);
  }
  std::iota(order.begin(), order.end(), 0u);
  return tree;
}

NeighbourTable knn_all(const KdTree& tree, const KnnAllOptions& options, const ProgressFn& progress) {
  const std::size_t n = tree.size();
  const std::size_t k = options.k;
  const std::size_t extra = options.include_self ? 0 : 1;
  if (k == 0) throw Error("knn_all: k=0; at least one neighbour is needed");
  if (k + extra > n)
    throw Error("knn_all: k=" + std::to_string(k) + " needs at least " + std::to_string(k + extra) +
                " points, the cloud has " + std::to_string(n));
  NeighbourTable table;
  table.k = k;
  table.indices.resize(n * k);
  table.dist2.resize(n * k);
  const auto& points = tree.cloud().points;
  std::atomic<std::size_t> done{0};
  constexpr std::size_t kChunk = 4096;  // points per scheduling unit
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel
  {
    std::vector<std::uint32_t> idx(k + extra);
    std::vector<float> d2(k + extra);
#pragma omp for schedule(dynamic, 1)
    for (std::size_t c = 0; c < chunks; ++c) {
      const std::size_t end = std::min(n, (c + 1) * kChunk);
      for (std::size_t i = c * kChunk; i < end; ++i) {
        std::uint32_t* row = table.indices.data() + i * k;
        float* row_d2 = table.dist2.data() + i * k;
        if (extra == 0) {
          tree.knn(points[i], k, row, row_d2);
          continue;
        }
        tree.knn(points[i], k + 1, idx.data(), d2.data());
        // Leave out the query point itself; with duplicates it need not be first.
        std::size_t self = k;
        for (std::size_t j = 0; j <= k; ++j)
          if (idx[j] == i) {
            self = j;
            break;
          }
        for (std::size_t j = 0, o = 0; j <= k && o < k; ++j) {
          if (j == self) continue;
          row[o] = idx[j];
          row_d2[o] = d2[j];
          ++o;
        }
      }
      const std::size_t finished = done.fetch_add(1) + 1;
#ifdef _OPENMP
      if (omp_get_thread_num() == 0)
#endif
        report(progress, "neighbours", static_cast<double>(finished) / chunks);
    }
  }
  return table;
}

double mean_spacing(const KdTree& tree, std::size_t max_samples) {
  const std::size_t n = tree.size();
  if (n < 2) throw Error("mean_spacing: needs at least 2 points, the cloud has " + std::to_string(n));
  if (max_samples == 0) throw Error("mean_spacing: max_samples=0");
  const std::size_t samples = std::min(n, max_samples);
  const auto& points = tree.cloud().points;
  std::vector<double> nearest(samples);
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = samples == n ? s : (s * n) / samples;
    std::uint32_t idx[2];
    float d2[2];
    const std::size_t found = tree.knn(points[i], 2, idx, d2);
    // With duplicates the query's own index may come second; either way the other one counts.
    const float other = (found == 2) ? (idx[0] == i ? d2[1] : d2[0]) : 0.f;
    nearest[s] = std::sqrt(static_cast<double>(other));
  }
  // Summed in a fixed order so the result does not depend on the thread count.
  double sum = 0;
  for (double d : nearest) sum += d;
  return sum / static_cast<double>(samples);
}

namespace {

// Distance from each sampled point to its nearest point at a positive distance (-1 where more
// than 15 copies sit on it).
std::vector<double> distinct_nearest(const KdTree& tree, std::size_t max_samples, const char* function) {
  const std::size_t n = tree.size();
  if (n < 2) throw Error(std::string(function) + ": needs at least 2 points, the cloud has " + std::to_string(n));
  if (max_samples == 0) throw Error(std::string(function) + ": max_samples=0");
  const std::size_t samples = std::min(n, max_samples);
  const auto& points = tree.cloud().points;
  // A subset is strided in input order, not in the tree's (axis-bound) order: the same points
  // whatever the pose.
  std::vector<std::uint32_t> pick;
  if (samples < n) {
    const std::vector<std::uint32_t> order = in_input_order(tree.cloud());
    for (std::size_t s = 0; s < samples; ++s) pick.push_back(order[(s * n) / samples]);
    std::sort(pick.begin(), pick.end());  // queried in storage order, which is faster
  }
  std::vector<double> nearest(samples, -1);
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = samples == n ? s : pick[s];
    // The nearest point at a positive distance among the 16 nearest (more copies than that of one
    // point are not counted: the sample is then dropped).
    std::uint32_t idx[16];
    float d2[16];
    const std::size_t found = tree.knn(points[i], 16, idx, d2);
    for (std::size_t k = 0; k < found; ++k)
      if (d2[k] > 0) {
        nearest[s] = std::sqrt(static_cast<double>(d2[k]));
        break;
      }
  }
  return nearest;
}

}  // namespace

double mean_distinct_spacing(const KdTree& tree, std::size_t max_samples) {
  const std::vector<double> nearest = distinct_nearest(tree, max_samples, "mean_distinct_spacing");
  double sum = 0;
  std::size_t counted = 0;
  for (double d : nearest)
    if (d >= 0) {
      sum += d;
      ++counted;
    }
  return counted == 0 ? 0.0 : sum / static_cast<double>(counted);
}

double median_spacing(const KdTree& tree, std::size_t max_samples) {
  std::vector<double> nearest = distinct_nearest(tree, max_samples, "median_spacing");
  nearest.erase(std::remove(nearest.begin(), nearest.end(), -1.0), nearest.end());
  if (nearest.empty()) return 0.0;
  return upper_median(nearest);
}

}  // namespace cloudcurves
