// Part B's estimates on CGAL's CAD meshes (meshes/*.off from Debian's libcgal-demo package,
// support/cgal_data.h), sampled as the crease benchmark samples them; skipped without the data.
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/sample/mesh_sampler.h>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace cloudcurves
