#include "open_border.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "side_plane.h"

namespace cloudcurves::features_detail {

std::vector<std::uint8_t> at_open_border(const FeatureInput& input, const KdTree& tree, double spacing,
                                         const std::vector<std::uint32_t>& at, const CrestOptions& o) {
  validate(input, "at_open_border");
  validate(o, "at_open_border");
  validate_line_points(input, tree, spacing, at, "at_open_border");
  const double one_face = std::cos(30 * M_PI / 180);
  std::vector<std::uint8_t> out(at.size(), 0);
#pragma omp parallel if (at.size() > 256)
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 64)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(at.size()); ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t i = at[k];
      const Vec3f t = line_direction(input, i), u = across_direction(input, i);
      if (!t.allFinite() || !u.allFinite()) continue;
      const SideWindow w = crease_window(input.positions[i].cast<double>(), t.cast<double>(), u.cast<double>(), spacing, o);
      tree.radius_unordered(input.positions[i], static_cast<float>(w.width), found);
      LocalPlane plane_a, plane_b;
      Vec3d normal_a = Vec3d::Zero(), normal_b = Vec3d::Zero();
      const bool a = side_plane(input, found, w, 1, plane_a, &normal_a);
      const bool b = side_plane(input, found, w, -1, plane_b, &normal_b);
      if (a == b) continue;  // surface on both sides, or on neither
      // The other side one face, and the point on it: its own normal within the same angle of the
      // face's plane (beside a crease it leans towards the face beyond).
      const LocalPlane& face = a ? plane_a : plane_b;
      const Vec3d own = input.d1[i].cross(input.d2[i]).cast<double>().normalized();
      out[k] = (a ? normal_a : normal_b).norm() >= one_face && std::abs(own.dot(face.fit.normal)) >= one_face;
    }
  }
  return out;
}

}  // namespace cloudcurves::features_detail
