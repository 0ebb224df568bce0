#pragma once
// A k-d hierarchy over a cloud whose nodes carry aggregated moments (count, centroid, central
// second moments, bounding box and radius), so that sums of a smooth weight over many far points
// can be evaluated in bulk (Barnes-Hut style). It is what makes the first PointProjection
// iteration (method.md A.3), which touches every point, cost far less than O(N).
//
// Internal to the library (ProjectionContext holds one); the options are public, in projection.h.
// The tree copies the points (in its own spatial order), so it does not depend on the cloud
// after construction. All coordinates are in the cloud's local frame.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/project/projection.h>  // MomentTreeOptions

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves {

// 96 bytes, in depth-first order: a node's left child follows it directly.
struct MomentNode {
  Vec3d centroid = Vec3d::Zero();  // mean of the node's points
  // Sum over the node's points of (p - centroid)(p - centroid)^T: xx, xy, xz, yy, yz, zz (float:
  // it only feeds the bulk approximation, whose own error is far larger).
  float second[6] = {0, 0, 0, 0, 0, 0};
  float box_min[3] = {0, 0, 0};    // bounding box of the node's points
  float box_max[3] = {0, 0, 0};
  float radius = 0;                // max |p - centroid| over the node's points (rounded up)
  std::uint32_t begin = 0, end = 0;  // the node's points are points()[begin..end)
  std::uint32_t right = 0;           // right child; 0 for a leaf (the left child is this + 1)

  bool leaf() const { return right == 0; }
  std::uint32_t count() const { return end - begin; }
};


class MomentTree {
 public:
  // Builds the hierarchy (median splits along the longest box side). Throws Error for an empty
  // cloud, a non-finite point, more than 2^32 - 1 points or a leaf size outside 1..4096.
  explicit MomentTree(const Cloud& cloud, const MomentTreeOptions& options = {});

  const std::vector<MomentNode>& nodes() const { return nodes_; }
  // The points in tree order; cloud_index()[i] is the cloud index of points()[i].
  const std::vector<Vec3f>& points() const { return points_; }
  const std::vector<std::uint32_t>& cloud_index() const { return cloud_index_; }
  std::size_t size() const { return points_.size(); }
  std::size_t memory_bytes() const;

 private:
  std::vector<MomentNode> nodes_;
  std::vector<Vec3f> points_;
  std::vector<std::uint32_t> cloud_index_;
};

}  // namespace cloudcurves
