#include "moment_tree.h"

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace cloudcurves {

namespace {

struct Builder {
  std::vector<MomentNode>& nodes;
  const std::vector<Vec3f>& points;  // the cloud's, in cloud order
  std::vector<std::uint32_t>& perm;  // tree order -> cloud index, sorted in place
  std::uint32_t leaf_size;

  // Fills node `id` (already allocated) over perm[begin, end) and recurses.
  void build(std::uint32_t id, std::uint32_t begin, std::uint32_t end) {
    Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
    Vec3d hi = -lo;
    Vec3d sum = Vec3d::Zero();
    for (std::uint32_t i = begin; i < end; ++i) {
      const Vec3d p = points[perm[i]].cast<double>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      sum += p;
    }
    const Vec3d centroid = sum / static_cast<double>(end - begin);
    double second[6] = {0, 0, 0, 0, 0, 0};
    double radius2 = 0;
    for (std::uint32_t i = begin; i < end; ++i) {
      const Vec3d d = points[perm[i]].cast<double>() - centroid;
      second[0] += d.x() * d.x();
      second[1] += d.x() * d.y();
      second[2] += d.x() * d.z();
      second[3] += d.y() * d.y();
      second[4] += d.y() * d.z();
      second[5] += d.z() * d.z();
      radius2 = std::max(radius2, d.squaredNorm());
    }
    {
      MomentNode& node = nodes[id];
      node.centroid = centroid;
      for (int k = 0; k < 6; ++k) node.second[k] = static_cast<float>(second[k]);
      for (int d = 0; d < 3; ++d) {
        node.box_min[d] = static_cast<float>(lo[d]);  // exact: the points are floats
        node.box_max[d] = static_cast<float>(hi[d]);
      }
      node.radius = std::nextafter(static_cast<float>(std::sqrt(radius2)), std::numeric_limits<float>::infinity());
      node.begin = begin;
      node.end = end;
    }
    const Vec3d extent = hi - lo;
    if (end - begin <= leaf_size || extent.maxCoeff() == 0) return;  // equal points stay one leaf
    int axis = 0;
    extent.maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    // Median split on the longest side: a balanced tree of depth log2(N / leaf).
    std::nth_element(perm.begin() + begin, perm.begin() + mid, perm.begin() + end, [&](std::uint32_t a, std::uint32_t b) {
      const float pa = points[a][axis], pb = points[b][axis];
      return pa < pb || (pa == pb && a < b);
    });
    // Depth-first layout: the left subtree directly after its parent, then the right one, so a
    // walk down the tree reads memory mostly forwards.
    const auto left = static_cast<std::uint32_t>(nodes.size());
    nodes.emplace_back();
    build(left, begin, mid);
    const auto right = static_cast<std::uint32_t>(nodes.size());
    nodes.emplace_back();
    nodes[id].right = right;
    build(right, mid, end);
  }
};

}  // namespace

MomentTree::MomentTree(const Cloud& cloud, const MomentTreeOptions& options) {
  if (cloud.empty()) throw Error("MomentTree: the cloud is empty");
  if (cloud.size() >= std::numeric_limits<std::uint32_t>::max())
    throw Error("MomentTree: " + std::to_string(cloud.size()) + " points exceed 2^32 - 1");
  if (options.leaf_size < 1 || options.leaf_size > 4096)
    throw Error("MomentTree: leaf_size=" + std::to_string(options.leaf_size) + " is outside 1..4096");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite()) throw Error("MomentTree: point " + std::to_string(i) + " is not finite");
  cloud_index_.resize(cloud.size());
  std::iota(cloud_index_.begin(), cloud_index_.end(), 0u);
  nodes_.reserve(4 * (cloud.size() / static_cast<std::size_t>(options.leaf_size) + 1));
  nodes_.emplace_back();
  Builder builder{nodes_, cloud.points, cloud_index_, static_cast<std::uint32_t>(options.leaf_size)};
  builder.build(0, 0, static_cast<std::uint32_t>(cloud.size()));
  nodes_.shrink_to_fit();
  points_.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) points_[i] = cloud.points[cloud_index_[i]];
}

std::size_t MomentTree::memory_bytes() const {
  return nodes_.capacity() * sizeof(MomentNode) + points_.capacity() * sizeof(Vec3f) +
         cloud_index_.capacity() * sizeof(std::uint32_t);
}

}  // namespace cloudcurves
