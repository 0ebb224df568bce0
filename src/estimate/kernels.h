#pragma once
// Per-point kernels of the first stages (neighbours.cpp, normals.cpp, selection.cpp), kept apart
// from the loops so that a fused pass could reuse them bit for bit. (Fusing the three passes into
// one was tried and measured no faster: the k-d tree's nodes drop out of cache between queries.)
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/estimate/selection.h>
#include <cloudcurves/index/kdtree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves::estimate_detail {

// The k nearest other points of point i (find_neighbours' row); one per thread.
class KnnQuery {
 public:
  explicit KnnQuery(std::size_t k) : k_(k), idx_(k + 1), d2_(k + 1) {}
  void row(const KdTree& tree, const Vec3f* points, std::size_t i, std::uint32_t* out);

 private:
  std::size_t k_;
  std::vector<std::uint32_t> idx_;
  std::vector<float> d2_;
};

// PCA normal (unit float, NaN when degenerate) of points[i] and its k neighbours `row`.
Vec3f pca_normal_at(const Vec3f* points, std::size_t i, const std::uint32_t* row, std::size_t k);

// The angle criterion at one point (method.md B.2); holds its parameters and scratch space, so make
// one per thread.
class AngleSelector {
 public:
  AngleSelector(std::size_t k, double angle_deg);
  // Selects among row[0..count) (count <= k) around points[i] with unit normal `normal` (NaN: none
  // kept). Returns how many it kept: kept()[0..), far2 the squared distance of the farthest.
  std::size_t select(const Vec3f* points, std::size_t i, const Vec3f& normal, const std::uint32_t* row,
                     std::size_t count, float& far2);
  const std::uint32_t* kept() const { return idx_.data(); }
  std::size_t cap() const { return cap_; }

 private:
  std::size_t k_, cap_;
  bool keep_all_, acute_, can_saturate_;
  float cos_alpha_, cos2_alpha_, cos_gap_;
  std::vector<float> tu_, tv_, t2_, d2_, eu_, ev_, around_;
  std::vector<std::uint32_t> idx_, order_;
};

// Collects the kept rows of all points in parallel, each point into its own slot of `cap`
// entries of one slab (advised for huge pages: per-chunk vectors faulted in 4 KiB pages cost a
// third of the selection's time on a cold run), and packs them into the CSR arrays at the end.
class KeptBuilder {
 public:
  KeptBuilder(std::size_t n, std::size_t cap);
  // Point i keeps kept[0..count), count <= cap; any thread, each i once.
  void add(std::size_t i, const std::uint32_t* kept, std::size_t count, float spacing);
  KeptNeighbours finish();

 private:
  std::size_t n_, cap_;
  KeptNeighbours out_;
  std::vector<std::uint32_t> slab_;
};

}  // namespace cloudcurves::estimate_detail
