// The Goldfeather-Interrante cubic fit at one point (estimate/cubic_fit.h, method.md B.4): exact
// recovery of a cubic height field, signs and directions, the degenerate statuses.
#include <cloudcurves/estimate/cubic_fit.h>
#include <cloudcurves/sample/random.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

// Point 0 at the origin of a frame (u, v, w) = rotation r of the axes, with n = w, and `count`
// neighbours on the height field w = f(u, v) with its exact normals.
struct Patch {
  std::vector<Vec3f> points, normals;
  std::vector<std::uint32_t> nbrs;
};

Patch cubic_patch(double A, double B, double C, double D, double E, double F, double G, const Eigen::Matrix3d& r,
                  int count, double radius, std::uint64_t seed) {
  sample::Rng rng(seed);
  Patch p;
  p.points.push_back(Vec3f::Zero());
  p.normals.push_back(r.col(2).cast<float>());
  for (int m = 0; m < count; ++m) {
    const double t = 2 * M_PI * (m + 0.3 * rng.uniform()) / count, s = radius * (0.5 + 0.5 * rng.uniform());
    const double u = s * std::cos(t), v = s * std::sin(t);
    const double w = A / 2 * u * u + B * u * v + C / 2 * v * v + D * u * u * u + E * u * u * v + F * u * v * v + G * v * v * v;
    const double wu = A * u + B * v + 3 * D * u * u + 2 * E * u * v + F * v * v;
    const double wv = B * u + C * v + E * u * u + 2 * F * u * v + 3 * G * v * v;
    p.points.push_back((r * Vec3d(u, v, w)).cast<float>());
    p.normals.push_back((r * Vec3d(-wu, -wv, 1).normalized()).cast<float>());
    p.nbrs.push_back(static_cast<std::uint32_t>(m + 1));
  }
  return p;
}

TEST(CubicFit, RecoversACubicHeightFieldExactly) {
  sample::Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(M_PI * rng.uniform(), sample::uniform_unit_vector(rng)).toRotationMatrix();
    const double A = rng.uniform(-2, 2), B = rng.uniform(-1, 1), C = rng.uniform(-2, 2);
    const Patch p = cubic_patch(A, B, C, rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), r,
                                8, 0.1, 100 + trial);
    const PointCurvature c = fit_point_curvature(p.points, p.normals, 0, p.nbrs.data(), p.nbrs.size());
    ASSERT_EQ(c.status, PointStatus::ok);
    // Expected: minus the eigenvalues of [[A, B], [B, C]] (w is the outward normal).
    const double mean = 0.5 * (A + C), rad = std::hypot(0.5 * (A - C), B);
    EXPECT_NEAR(c.k1, rad - mean, 2e-5) << trial;  // float coordinates: ~1e-8 / 0.1^2 x conditioning
    EXPECT_NEAR(c.k2, -rad - mean, 2e-5) << trial;
    // d1 is the eigenvector of the smaller eigenvalue (of k1), in the tangent plane.
    Eigen::Matrix2d W;
    W << A, B, B, C;
    const Vec3d d1 = r.transpose() * c.d1.cast<double>();
    EXPECT_NEAR(d1.z(), 0, 1e-5);
    if (rad > 0.1) {
      EXPECT_NEAR((W * d1.head<2>()).dot(d1.head<2>()), mean - rad, 1e-4) << trial;
    }
    EXPECT_NEAR(c.d1.cross(c.d2).dot(p.normals[0]), 1.0, 1e-5);
  }
}

TEST(CubicFit, SphereCapSignsConvexPositive) {
  // Outward normals of a sphere of radius 4 around the north pole: k1 = k2 = +0.25.
  Patch p;
  p.points.push_back(Vec3f(0, 0, 4));
  p.normals.push_back(Vec3f(0, 0, 1));
  for (int m = 0; m < 8; ++m) {
    const double t = 2 * M_PI * m / 8 + 0.1 * m * m, phi = 0.05 + 0.01 * (m % 3);
    const Vec3d q(std::sin(phi) * std::cos(t), std::sin(phi) * std::sin(t), std::cos(phi));
    p.points.push_back((4 * q).cast<float>());
    p.normals.push_back(q.cast<float>());
    p.nbrs.push_back(static_cast<std::uint32_t>(m + 1));
  }
  const PointCurvature c = fit_point_curvature(p.points, p.normals, 0, p.nbrs.data(), p.nbrs.size());
  ASSERT_EQ(c.status, PointStatus::ok);
  EXPECT_NEAR(c.k1, 0.25, 1e-3);
  EXPECT_NEAR(c.k2, 0.25, 1e-3);
  // Inward normals: the same surface seen from inside is concave.
  Patch inward = p;
  for (Vec3f& n : inward.normals) n = -n;
  const PointCurvature i = fit_point_curvature(inward.points, inward.normals, 0, inward.nbrs.data(), inward.nbrs.size());
  EXPECT_NEAR(i.k1, -0.25, 1e-3);
  EXPECT_NEAR(i.k2, -0.25, 1e-3);
}

TEST(CubicFit, DegenerateCasesAreStatusesWithNaN) {
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  Patch p = cubic_patch(1, 0, 1, 0, 0, 0, 0, id, 6, 0.1, 5);
  // Too few kept neighbours.
  PointCurvature c = fit_point_curvature(p.points, p.normals, 0, p.nbrs.data(), 2);
  EXPECT_EQ(c.status, PointStatus::too_few_neighbours);
  EXPECT_TRUE(std::isnan(c.k1) && std::isnan(c.k2) && std::isnan(c.d1.x()) && std::isnan(c.d2.x()));
  // No normal.
  Patch q = p;
  q.normals[0] = Vec3f::Constant(std::nanf(""));
  EXPECT_EQ(fit_point_curvature(q.points, q.normals, 0, q.nbrs.data(), q.nbrs.size()).status, PointStatus::degenerate_normal);
  // Neighbour normals at 90 degrees: only the 3 height rows remain for 7 unknowns.
  q = p;
  for (std::size_t m = 1; m < q.normals.size(); ++m) q.normals[m] = Vec3f(1, 0, 0);
  c = fit_point_curvature(q.points, q.normals, 0, q.nbrs.data(), 3);
  EXPECT_EQ(c.status, PointStatus::degenerate_fit);
  EXPECT_TRUE(std::isnan(c.k1));
  // All neighbours on one line through p: the columns in v are zero.
  Patch line;
  line.points.push_back(Vec3f::Zero());
  line.normals.push_back(Vec3f(0, 0, 1));
  for (int m = 1; m <= 6; ++m) {
    line.points.push_back(Vec3f(0.01f * (m % 2 ? m : -m), 0, 0));
    line.normals.push_back(Vec3f(0, 0, 1));
    line.nbrs.push_back(static_cast<std::uint32_t>(m));
  }
  EXPECT_EQ(fit_point_curvature(line.points, line.normals, 0, line.nbrs.data(), 6).status, PointStatus::degenerate_fit);
  EXPECT_STREQ(status_name(PointStatus::degenerate_fit), "degenerate-fit");
}

TEST(CubicFit, BadOptionsThrow) {
  CubicFitOptions o;
  o.min_neighbours = 2;
  EXPECT_NE(test::error_of([&] { validate(o, "f"); }).find("min_neighbours=2"), std::string::npos);
  o = {};
  o.min_normal_cos = 1;
  EXPECT_NE(test::error_of([&] { validate(o, "f"); }).find("min_normal_cos=1"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
