#pragma once
// Ground truth for feature lines on triangle meshes, as the crease benchmark takes it: mesh edges
// whose two faces' normals differ by more than an angle, ridge where the edge is convex, valley
// where concave; scored with ridge_recall_precision. Test-only.
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/io/mesh_io.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "ridge_score.h"

namespace cloudcurves::test {

struct Crease {
  Vec3d a, b;
  bool ridge = true;
};

// The sharp edges of a closed, consistently oriented (outward) mesh.
inline std::vector<Crease> mesh_creases(const TriangleMesh& mesh, double min_angle_deg = 30) {
  std::vector<Vec3d> normal;
  for (const auto& t : mesh.triangles) {
    const Vec3d& p = mesh.vertices[t[0]];
    normal.push_back((mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).normalized());
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> faces;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<Crease> out;
  const double cos_min = std::cos(min_angle_deg * M_PI / 180);
  for (const auto& [edge, fs] : faces) {
    if (fs.size() != 2 || normal[fs[0]].dot(normal[fs[1]]) >= cos_min) continue;
    std::uint32_t other = 0;
    for (std::uint32_t v : mesh.triangles[fs[1]])
      if (v != edge.first && v != edge.second) other = v;
    const bool convex = (mesh.vertices[other] - mesh.vertices[edge.first]).dot(normal[fs[0]]) < 0;
    out.push_back({mesh.vertices[edge.first], mesh.vertices[edge.second], convex});
  }
  return out;
}

// Each polyline with points inserted so that no piece is longer than `step` (ridge_recall_precision
// counts vertices, so both sides must be sampled finely against its tolerance).
inline std::vector<std::vector<Vec3d>> densified(const std::vector<std::vector<Vec3d>>& polylines, double step) {
  std::vector<std::vector<Vec3d>> out;
  for (const auto& line : polylines) {
    std::vector<Vec3d> dense;
    for (std::size_t k = 1; k < line.size(); ++k) {
      const Vec3d a = line[k - 1], b = line[k];
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int s = 0; s < pieces; ++s) dense.push_back(a + (b - a) * (static_cast<double>(s) / pieces));
    }
    if (!line.empty()) dense.push_back(line.back());
    out.push_back(std::move(dense));
  }
  return out;
}

inline double f1(const RidgeScore& s) {
  return s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0;
}

// The lines' polylines (all, or one type) in world coordinates.
inline std::vector<std::vector<Vec3d>> polylines(const FeatureLines& lines, const Vec3d& origin,
                                                 int type = -1 /* -1 all, else FeatureType */) {
  std::vector<std::vector<Vec3d>> out;
  for (const FeatureLine& l : lines.lines) {
    if (type >= 0 && static_cast<int>(l.type) != type) continue;
    std::vector<Vec3d> p;
    for (const Vec3d& q : l.polyline) p.push_back(origin + q);
    out.push_back(std::move(p));
  }
  return out;
}

inline std::vector<std::vector<Vec3d>> crease_polylines(const std::vector<Crease>& creases, int type = -1) {
  std::vector<std::vector<Vec3d>> out;
  for (const Crease& c : creases)
    if (type < 0 || (type == static_cast<int>(FeatureType::ridge)) == c.ridge) out.push_back({c.a, c.b});
  return out;
}

}  // namespace cloudcurves::test
