// Area-uniform samples of a triangle mesh: a triangle drawn from the cumulative areas, then a
// uniform point in it (the square-root barycentric map).
#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/mesh_sampler.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cloudcurves::sample {

Cloud sample_mesh(const TriangleMesh& mesh, const SampleOptions& options) {
  validate(options, "sample_mesh");
  if (mesh.triangles.empty()) throw Error("sample_mesh: the mesh has no triangles");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) throw Error("sample_mesh: vertex " + std::to_string(i) + " is not finite");
  // The same local frame as the readers use: large coordinates are shifted so float32 keeps them.
  Vec3d origin = Vec3d::Zero();
  const Vec3d& first = mesh.vertices.at(mesh.triangles.front()[0]);
  if (first.cwiseAbs().maxCoeff() > 1.0e4) origin = (first / 1000.0).array().round().matrix() * 1000.0;

  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (std::uint32_t v : tri)
      if (v >= mesh.vertices.size())
        throw Error("sample_mesh: triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) +
                    " of " + std::to_string(mesh.vertices.size()));
    const Vec3d& a = mesh.vertices[tri[0]];
    total += 0.5 * (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a).norm();
    cumulative[t] = total;
  }
  if (!(total > 0) || !std::isfinite(total)) throw Error("sample_mesh: the mesh has zero area");

  const SampleDraw draw = [&](Rng& rng) {
    const double target = rng.uniform() * total;
    const std::size_t t = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin()),
        cumulative.size() - 1);
    const auto& tri = mesh.triangles[t];
    const Vec3d a = mesh.vertices[tri[0]] - origin, b = mesh.vertices[tri[1]] - origin,
                c = mesh.vertices[tri[2]] - origin;
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    SurfaceSample s;
    s.point = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
    const Vec3d n = (b - a).cross(c - a);
    s.normal = n.norm() > 0 ? Vec3d(n.normalized()) : Vec3d::UnitZ();
    s.primitive = static_cast<int>(t);
    return s;
  };
  Cloud cloud = sample_surface(options, "sample_mesh", draw, "face");
  cloud.origin = origin;
  return cloud;
}

}  // namespace cloudcurves::sample
