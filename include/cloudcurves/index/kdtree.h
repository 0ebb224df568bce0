#pragma once
// k-d tree over a cloud's points (nanoflann behind a small class) with k-nearest and radius
// queries, and batch queries over every point in parallel.
//
// The tree holds a view of cloud.points: the cloud must outlive the tree and its points must not
// change while the tree exists. Queries are in the cloud's local frame (the same frame as
// cloud.points; world = cloud.origin + local).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace cloudcurves {

struct Neighbour {
  std::uint32_t index;
  float dist2;  // squared distance to the query
};

struct KdTreeOptions {
  int leaf_size = 32;  // points per leaf: 16-32 query equally fast, 32 halves the node memory
};

class KdTree {
 public:
  // Builds the tree over `cloud` as it is. Throws Error for an empty cloud or a bad leaf size.
  explicit KdTree(const Cloud& cloud, const KdTreeOptions& options = {});
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  std::size_t size() const;
  const Cloud& cloud() const { return *cloud_; }

  // The min(k, size()) nearest points to `query`, nearest first (a cloud point equal to the query
  // is included). Writes to indices[0..) and dist2[0..); returns the count.
  std::size_t knn(const Vec3f& query, std::size_t k, std::uint32_t* indices, float* dist2) const;
  std::vector<Neighbour> knn(const Vec3f& query, std::size_t k) const;

  // Every point within `radius` (a true distance, not squared) of `query`, nearest first.
  // Throws Error for a negative or NaN radius.
  void radius(const Vec3f& query, float radius, std::vector<Neighbour>& out) const;
  // The same points in no particular order (faster: no sort), for callers whose result does not
  // depend on the order (a count, a median, a maximum).
  void radius_unordered(const Vec3f& query, float radius, std::vector<Neighbour>& out) const;
  std::vector<Neighbour> radius(const Vec3f& query, float radius) const;

  // Bytes held by the tree (nodes and index array), not counting the cloud.
  std::size_t memory_bytes() const;

 private:
  friend KdTree index_cloud(Cloud& cloud, const KdTreeOptions& options);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const Cloud* cloud_;
};

// Builds the tree and reorders the cloud (points, normals, colours, fields) into the tree's leaf
// order, so that points close in space are close in memory: all-points queries then run about 3x
// faster. cloud.input_order records the source order, which the writers restore. This is how
// the CLI indexes every cloud it loads.
KdTree index_cloud(Cloud& cloud, const KdTreeOptions& options = {});

// The k nearest neighbours of every point: row i holds point i's neighbours, nearest first.
struct NeighbourTable {
  std::size_t k = 0;                  // neighbours per row
  std::vector<std::uint32_t> indices; // size() * k
  std::vector<float> dist2;           // size() * k, squared distances
  std::size_t size() const { return k == 0 ? 0 : indices.size() / k; }
  const std::uint32_t* row(std::size_t i) const { return indices.data() + i * k; }
  const float* row_dist2(std::size_t i) const { return dist2.data() + i * k; }
};

struct KnnAllOptions {
  std::size_t k = 30;          // neighbours per point (M of method.md B.1)
  bool include_self = false;   // false: the query point itself is left out of its row
};

// Runs in parallel over all points; the result does not depend on the thread count.
// Throws Error if k is 0 or not smaller than the number of points (k + 1 with include_self off).
NeighbourTable knn_all(const KdTree& tree, const KnnAllOptions& options = {}, const ProgressFn& progress = {});

// Mean distance from a point to its nearest other point, in cloud units. Exact over all points
// up to `max_samples`, else over an evenly strided subset of that many (deterministic).
// Duplicate points count with distance 0. Throws Error for fewer than 2 points.
double mean_spacing(const KdTree& tree, std::size_t max_samples = 200000);
// The same with duplicates skipped: the mean distance to the nearest point at a positive distance
// (0 when every point sits on others). Merged scans repeat points; lengths that scale with the
// spacing (feature-line slices) need the sampling density, not the duplicates.
double mean_distinct_spacing(const KdTree& tree, std::size_t max_samples = 200000);
// The median of the same distances: a stray point, or a few thousand, cannot move it, where one
// point far away moves the mean without bound. Every length the feature lines derive from the
// cloud is a multiple of this.
double median_spacing(const KdTree& tree, std::size_t max_samples = 200000);

}  // namespace cloudcurves
