// Part B's estimates on CGAL's CAD meshes (meshes/*.off from Debian's libcgal-demo package,
// support/cgal_data.h), sampled as the crease benchmark samples them; skipped without the data.
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/sample/mesh_sampler.h>

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "support/cgal_data.h"
#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

TEST(RealMeshes, RotorAtFiftyThousandPointsHasOutwardNormals) {
  // The rotor is a drum whose wall is about 5.8 spacings thick at 50k points, thinner than the 30
  // nearest neighbours reach (6.6 spacings on a random sample): its normals mixed both faces, the
  // orientation's regions ran round the wall's rims, and the vote could not tell such a region in
  // from out, so the traversal decided, and turned the drum's inner face and one end inward (on
  // the crease benchmark's rotor at 50k points 60% of the normals away from the creases). With
  // the estimates on each point's own sheet (sheets.h), and a region whose voters disagree
  // oriented from its voters (orientation.h), they point out.
  const std::string path = test::cgal_data_file("meshes/rotor.off");
  if (path.empty()) GTEST_SKIP() << "CLOUDCURVES_CGAL_DATA_DIR is not set or lacks meshes/rotor.off";
  const TriangleMesh mesh = read_triangle_mesh(path);
  test::Indexed rotor(sample::sample_mesh(mesh, test::sampled(50000, 1, 0, /*normals=*/true)));
  const CurvatureField f = estimate_curvature(rotor.cloud, *rotor.tree);
  std::size_t outward = 0;
  for (std::size_t i = 0; i < f.size(); ++i) outward += f.normals[i].dot(rotor.cloud.normals[i]) > 0;
  const double share = static_cast<double>(outward) / static_cast<double>(f.size());
  // Measured: 0.9998; 0.785 before either change, 0.945 with the voters alone (own_sheet off).
  EXPECT_GE(share, 0.97) << f.sheet_cuts << " rows cut";
}

// The share of the estimates' normals that point out of `part` (meshes/PART.off) sampled at 50k
// points with isotropic Gaussian noise of `noise` x its diagonal, estimated as `features`
// estimates (stray points left out, the noise measured and taken out); -1 without the data.
double noisy_outward_share(const std::string& part, double noise) {
  const std::string path = test::cgal_data_file("meshes/" + part + ".off");
  if (path.empty()) return -1;
  const TriangleMesh mesh = read_triangle_mesh(path);
  Cloud cloud = sample::sample_mesh(mesh, test::sampled(50000, 1, 0, /*normals=*/true));
  Vec3d lo = mesh.vertices.front(), hi = lo;
  for (const Vec3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, noise * (hi - lo).norm());
  for (Vec3f& p : cloud.points) p += Vec3d(gauss(rng), gauss(rng), gauss(rng)).cast<float>();
  const KdTree tree = index_cloud(cloud);
  FeaturePipeline pipeline(cloud, tree);
  const CurvatureField& f = pipeline.field(CurvatureOptions{});
  std::size_t outward = 0;
  for (std::size_t k = 0; k < f.size(); ++k)
    outward += f.normals[k].dot(cloud.normals[pipeline.kept_to_cloud()[k]]) > 0;
  return static_cast<double>(outward) / static_cast<double>(f.size());
}

TEST(RealMeshes, NoisyRotorHasOutwardNormals) {
  // With noise of 0.25% of the diagonal (about one spacing at 50k points) the smoothed creases
  // turn by less than the regions' 15 degrees per edge, and one region ran round the drum wall's
  // rims over most of the cloud, part of it turned inward; its 12 voters held one or two of that
  // part, too few to see it (orientation.cpp: voters in proportion to the region, more where they
  // disagree). On the crease benchmark's clouds the rotor went 0.78 -> 0.96 outward and the
  // spool 0.80 -> 0.99 (this sample's spool is 0.988 with either rule).
  const double share = noisy_outward_share("rotor", 0.0025);
  if (share < 0) GTEST_SKIP() << "CLOUDCURVES_CGAL_DATA_DIR is not set or lacks meshes/rotor.off";
  // Measured: 0.953; 0.882 with 12 voters per region.
  EXPECT_GE(share, 0.93);
}

}  // namespace
}  // namespace cloudcurves
