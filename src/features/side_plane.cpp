#include "side_plane.h"

#include <cloudcurves/core/error.h>

#include <Eigen/Geometry>
#include <string>

namespace cloudcurves::features_detail {

SideWindow crease_window(const Vec3d& q, const Vec3d& t, const Vec3d& u, double spacing, const CrestOptions& o) {
  SideWindow w;
  w.q = q;
  w.t = t;
  w.u = u;
  w.gap = 1.5 * spacing;
  w.width = 2 * o.suppress_radius;
  w.along = 2 * o.slice;
  return w;
}

void validate_line_points(const FeatureInput& input, const KdTree& tree, double spacing,
                          const std::vector<std::uint32_t>& at, const char* function) {
  const std::string f = function;
  if (tree.size() != input.size) throw Error(f + ": the tree is over another cloud");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw Error(f + ": spacing must be positive");
  for (std::uint32_t i : at)
    if (i >= input.size)
      throw Error(f + ": point " + std::to_string(i) + " is outside the input (" + std::to_string(input.size) +
                  " points)");
}

bool side_plane(const FeatureInput& input, const std::vector<Neighbour>& found, const SideWindow& w, double side,
                LocalPlane& plane, Vec3d* mean_normal) {
  std::vector<std::uint32_t> members;
  Vec3d normal_sum = Vec3d::Zero();
  std::size_t normals = 0;
  const bool by_normal = w.sheet.squaredNorm() > 0;
  for (const Neighbour& f : found) {
    const Vec3d e = input.positions[f.index].cast<double>() - w.q;
    const double across = side * e.dot(w.u);
    if (!(across > w.gap && across <= w.width && std::abs(e.dot(w.t)) <= w.along &&
          std::abs(e.dot(w.n)) <= w.max_rise * across + w.slack))
      continue;
    if (!by_normal && !mean_normal) {
      members.push_back(f.index);
      continue;
    }
    const Vec3d normal = input.d1[f.index].cross(input.d2[f.index]).cast<double>();
    if (by_normal && !(normal.dot(w.sheet) > 0)) continue;
    members.push_back(f.index);
    if (normal.allFinite()) {
      normal_sum += normal;
      ++normals;
    }
  }
  if (members.size() < 6) return false;
  plane = fit_local_plane(input.positions, members.data(), members.size());
  if (mean_normal) *mean_normal = normals ? Vec3d(normal_sum / static_cast<double>(normals)) : Vec3d::Zero();
  return !plane.fit.degenerate;
}

}  // namespace cloudcurves::features_detail
