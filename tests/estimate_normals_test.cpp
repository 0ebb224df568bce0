// PCA and quadric normals (estimate/normals.h, method.md B.1) and the neighbour table
// (estimate/neighbours.h): the 3x3 solver near degenerate spectra, accuracy on a sphere, the
// degenerate statuses, agreement of find_neighbours with the k-d tree's knn_all.
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include "support/analytic.h"
#include <cloudcurves/sample/random.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::sampled;

// Angle between the lines through a and b (atan2: acos loses everything below 1.5e-8 rad).
double line_angle(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

Eigen::Matrix3d with_spectrum(const Vec3d& eigenvalues, sample::Rng& rng, Vec3d* smallest) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI * rng.uniform(), sample::uniform_unit_vector(rng)));
  const Eigen::Matrix3d r = q.toRotationMatrix();
  *smallest = r.col(0);
  return r * eigenvalues.asDiagonal() * r.transpose();
}

TEST(PcaNormal, MatchesTheIterativeSolverAcrossSpectra) {
  sample::Rng rng(5);
  // (lambda0, lambda1, lambda2): planes with isotropic and strip-like spread, nearly double
  // roots at the bottom (strips) and at the top (discs), tiny but separated normals.
  const Vec3d spectra[] = {{0, 1, 1},        {1e-3, 1, 1},    {0, 1, 1 + 1e-12}, {1e-6, 1e-3, 1},
                           {0, 1e-4, 1},     {1e-5, 2e-5, 1}, {0.3, 0.5, 1},     {1e-9, 1e-8, 1e-6},
                           {2e-3, 2.001e-3, 1}};
  for (const Vec3d& e : spectra)
    for (int trial = 0; trial < 200; ++trial) {
      Vec3d expected;
      const Eigen::Matrix3d c = with_spectrum(e, rng, &expected);
      const PlaneFit fit = pca_normal(c);
      ASSERT_FALSE(fit.degenerate) << e.transpose();
      EXPECT_NEAR(fit.normal.norm(), 1.0, 1e-12);
      // Perturbation bound: about eps x the largest over the gap to the next eigenvalue.
      const double bound = 1e-13 * e(2) / (e(1) - e(0)) + 1e-14;
      EXPECT_LT(line_angle(fit.normal, expected), bound) << e.transpose() << " trial " << trial;
      EXPECT_NEAR(fit.eigenvalues(0), e(0), 1e-12 * e(2)) << e.transpose();
    }
}

TEST(PcaNormal, DegenerateSpectraHaveNoPlane) {
  sample::Rng rng(6);
  Vec3d unused;
  for (const Vec3d& e : {Vec3d(0, 0, 1), Vec3d(0, 1e-12, 1), Vec3d(1e-13, 1e-12, 1), Vec3d(0, 0, 0)}) {
    const PlaneFit fit = pca_normal(with_spectrum(e, rng, &unused));
    EXPECT_TRUE(fit.degenerate) << e.transpose();
    EXPECT_TRUE(std::isnan(fit.normal.x()));
  }
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 0) = std::nan("");
  EXPECT_TRUE(pca_normal(nan).degenerate);
}

TEST(Normals, SphereAccuracyPcaAndQuadric) {
  const Indexed s(sample::sample_sphere(2.0, sampled(20000, 3)));
  const NeighbourIndices nb = find_neighbours(*s.tree, 30);
  const std::vector<Vec3f> pca = estimate_normals(s.cloud.points, nb);
  const std::vector<Vec3f> quad = estimate_normals(s.cloud.points, nb, NormalMethod::quadric);
  const std::vector<Vec3f> refined = refine_normals(s.cloud.points, nb, pca);
  double pca_mean = 0, quad_mean = 0, quad_max = 0;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    const Vec3d exact = s.cloud.points[i].cast<double>();
    pca_mean += line_angle(pca[i].cast<double>(), exact);
    const double q = line_angle(quad[i].cast<double>(), exact);
    quad_mean += q;
    quad_max = std::max(quad_max, q);
    ASSERT_EQ(quad[i], refined[i]);
    ASSERT_GT(refined[i].dot(pca[i]), 0.f);  // refine_normals keeps the frame's side
  }
  pca_mean /= s.cloud.size();
  quad_mean /= s.cloud.size();
  // PCA tilts with the neighbourhood's asymmetry on a curved surface (measured 5.8e-3 rad); the
  // quadric's normal is ~100x closer (5e-5).
  EXPECT_LT(pca_mean, 1e-2);
  EXPECT_GT(pca_mean, 2e-3);
  EXPECT_LT(quad_mean, 2e-4);
  EXPECT_LT(quad_max, 2e-3);
}

TEST(Normals, CollinearNeighbourhoodsAreNaNAndFramesStayNaN) {
  Cloud line;
  for (int i = 0; i < 100; ++i) line.points.emplace_back(0.3f * i, -0.1f * i, 0.7f * i);
  const Indexed l(std::move(line));
  const NeighbourIndices nb = find_neighbours(*l.tree, 10);
  const std::vector<Vec3f> n = estimate_normals(l.cloud.points, nb, NormalMethod::quadric);
  for (const Vec3f& v : n) EXPECT_TRUE(std::isnan(v.x()));
  const std::vector<Vec3f> r = refine_normals(l.cloud.points, nb, n);
  for (const Vec3f& v : r) EXPECT_TRUE(std::isnan(v.x()));
}

TEST(Neighbours, SameNeighboursAsKnnAllWithoutTheDistances) {
  const Indexed s(sample::sample_torus(3, 1, sampled(5000, 8)));
  const NeighbourIndices nb = find_neighbours(*s.tree, 17);
  const NeighbourTable table = knn_all(*s.tree, {17, false});
  ASSERT_EQ(nb.size(), s.cloud.size());
  EXPECT_EQ(nb.indices, table.indices);
}

TEST(Neighbours, DuplicatesKeepTheOtherCopyAndBadKThrows) {
  Cloud c;
  for (int i = 0; i < 20; ++i) c.points.emplace_back(static_cast<float>(i), 0.f, 0.f);
  c.points.push_back(c.points[5]);
  const Indexed d(std::move(c));
  const NeighbourIndices nb = find_neighbours(*d.tree, 3);
  for (std::size_t i = 0; i < nb.size(); ++i) {
    for (std::size_t j = 0; j < 3; ++j) EXPECT_NE(nb.row(i)[j], i);
    if (d.cloud.points[i] == Vec3f(5, 0, 0)) {
      EXPECT_EQ(d.cloud.points[nb.row(i)[0]], Vec3f(5, 0, 0));
    }
  }
  EXPECT_NE(test::error_of([&] { find_neighbours(*d.tree, 21); }).find("k=21 needs at least 22 points"), std::string::npos);
  EXPECT_NE(test::error_of([&] { find_neighbours(*d.tree, 0); }).find("k=0"), std::string::npos);
  const NeighbourIndices wrong = find_neighbours(*d.tree, 2);
  std::vector<Vec3f> fewer(d.cloud.points.begin(), d.cloud.points.end() - 1);
  EXPECT_NE(test::error_of([&] { estimate_normals(fewer, wrong); }).find("estimate_normals"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
