#pragma once
// Ground truth for feature lines on triangle meshes, as the crease benchmark takes it: mesh edges
// whose two faces' normals differ by more than an angle, ridge where the edge is convex, valley
// where concave; and a line score, sampling both sides densely and counting the samples of each
// within a distance of the other. Test-only.
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/mesh_io.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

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

// Points every `step` along each polyline or segment.
inline std::vector<Vec3d> densify(const std::vector<std::vector<Vec3d>>& polylines, double step) {
  std::vector<Vec3d> out;
  for (const auto& line : polylines)
    for (std::size_t k = 1; k < line.size(); ++k) {
      const Vec3d a = line[k - 1], b = line[k];
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int s = 0; s < pieces; ++s) out.push_back(a + (b - a) * (static_cast<double>(s) / pieces));
      if (k + 1 == line.size()) out.push_back(b);
    }
  return out;
}

struct LineScore {
  double precision = 0, recall = 0;
  double f1() const { return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0; }
};

// The fraction of `found` within `tolerance` of `truth` (precision) and the other way round.
inline LineScore score_points(const std::vector<Vec3d>& found, const std::vector<Vec3d>& truth, double tolerance) {
  LineScore s;
  if (found.empty() || truth.empty()) return s;
  auto fraction_near = [tolerance](const std::vector<Vec3d>& from, const std::vector<Vec3d>& to) {
    Cloud c;
    for (const Vec3d& p : to) c.points.push_back(p.cast<float>());
    const KdTree tree(c);
    std::size_t near = 0;
    for (const Vec3d& p : from) near += std::sqrt(tree.knn(p.cast<float>(), 1)[0].dist2) <= tolerance;
    return static_cast<double>(near) / static_cast<double>(from.size());
  };
  s.precision = fraction_near(found, truth);
  s.recall = fraction_near(truth, found);
  return s;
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
