// Sample generators: determinism, exact counts, points on their exact surfaces, noise, normals,
// area uniformity, and the ground truth they expose (B-spline ray intersection, stone ridges).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include "support/analytic.h"
#include <cloudcurves/sample/bspline_patch.h>
#include "support/polyline_distance.h"
#include <cloudcurves/sample/random.h>
#include <cloudcurves/sample/shoe_last.h>
#include <cloudcurves/sample/stone_tool.h>
#include <cloudcurves/sample/surface_sampler.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

using namespace cloudcurves;
using namespace cloudcurves::sample;

namespace {

SampleOptions opts(std::size_t n, std::uint64_t seed = 1, double noise = 0, bool normals = true) {
  SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.noise = noise;
  o.normals = normals;
  return o;
}

// Stone tools are built once per seed (about 0.1 s each).
const StoneTool& tool(std::uint64_t seed = 1) {
  static std::map<std::uint64_t, StoneTool> cache;
  auto it = cache.find(seed);
  if (it == cache.end()) it = cache.emplace(seed, make_stone_tool(seed, 16)).first;
  return it->second;
}

struct Generator {
  std::string name;
  std::function<Cloud(const SampleOptions&)> make;
};

std::vector<Generator> generators() {
  return {
      {"sample_plane", [](const SampleOptions& o) { return sample_plane(4, 3, o); }},
      {"sample_sphere", [](const SampleOptions& o) { return sample_sphere(2, o); }},
      {"sample_cylinder", [](const SampleOptions& o) { return sample_cylinder(2, 5, o); }},
      {"sample_torus", [](const SampleOptions& o) { return sample_torus(3, 1, o); }},
      {"sample_saddle", [](const SampleOptions& o) { return sample_saddle(1, o); }},
      {"sample_box", [](const SampleOptions& o) { return sample_box(Vec3d(3, 2, 1), o); }},
      {"sample_bspline_patch", [](const SampleOptions& o) { return sample_bspline_patch(o); }},
      {"sample_shoe_last", [](const SampleOptions& o) { return sample_shoe_last(o); }},
      {"sample_stone_tool", [](const SampleOptions& o) { return sample_stone_tool(tool(), o); }},
  };
}

bool same_bytes(const Cloud& a, const Cloud& b) {
  if (a.size() != b.size() || a.normals.size() != b.normals.size() || a.fields.size() != b.fields.size()) return false;
  if (std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Vec3f)) != 0) return false;
  if (std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Vec3f)) != 0) return false;
  for (std::size_t f = 0; f < a.fields.size(); ++f)
    if (a.fields[f].values != b.fields[f].values) return false;
  return true;
}

// |count - expected| within `sigmas` binomial standard deviations (plus `slack` of n).
void expect_fraction(std::size_t count, std::size_t n, double p, double sigmas = 5, double slack = 0) {
  const double sd = std::sqrt(n * p * (1 - p));
  EXPECT_NEAR(static_cast<double>(count), n * p, sigmas * sd + slack * n) << "fraction " << double(count) / n << " vs " << p;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Options, determinism, counts

TEST(SampleOptions, BadOptionsThrowNamingTheFunctionAndValue) {
  for (const Generator& g : generators()) {
    try {
      g.make(opts(0));
      ADD_FAILURE() << g.name << " accepted points=0";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(g.name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("points=0"), std::string::npos) << e.what();
    }
    try {
      g.make(opts(10, 1, -0.5));
      ADD_FAILURE() << g.name << " accepted noise=-0.5";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(g.name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("noise=-0.5"), std::string::npos) << e.what();
    }
    EXPECT_THROW(g.make(opts(10, 1, std::numeric_limits<double>::quiet_NaN())), Error) << g.name;
    EXPECT_THROW(g.make(opts(10, 1, std::numeric_limits<double>::infinity())), Error) << g.name;
  }
}

TEST(SampleOptions, BadShapeParametersThrow) {
  EXPECT_THROW(sample_sphere(0, opts(10)), Error);
  EXPECT_THROW(sample_sphere(-1, opts(10)), Error);
  EXPECT_THROW(sample_plane(1, std::numeric_limits<double>::infinity(), opts(10)), Error);
  EXPECT_THROW(sample_cylinder(1, 0, opts(10)), Error);
  EXPECT_THROW(sample_torus(1, 1, opts(10)), Error);  // not a ring torus
  EXPECT_THROW(sample_torus(1, 2, opts(10)), Error);
  EXPECT_THROW(sample_saddle(0, opts(10)), Error);
  EXPECT_THROW(sample_box(Vec3d(1, 0, 1), opts(10)), Error);
  EXPECT_THROW(BSplinePatch(std::vector<Vec3d>(9, Vec3d::Zero()), 3, 3), Error);
  EXPECT_THROW(BSplinePatch(std::vector<Vec3d>(15, Vec3d::Zero()), 4, 4), Error);
  EXPECT_THROW(make_stone_tool(1, 0), Error);
  EXPECT_THROW(make_stone_tool(1, 41), Error);
  EXPECT_THROW(stone_ridges(tool(), 0), Error);
  EXPECT_THROW(stone_ridges(tool(), std::numeric_limits<double>::quiet_NaN()), Error);
  EXPECT_THROW(PolylineDistance({}, 0), Error);
}

TEST(SampleDeterminism, SameSeedSameBytesDifferentSeedDifferent) {
  for (const Generator& g : generators()) {
    const Cloud a = g.make(opts(5000, 7, 0.1)), b = g.make(opts(5000, 7, 0.1)), c = g.make(opts(5000, 8, 0.1));
    EXPECT_TRUE(same_bytes(a, b)) << g.name;
    EXPECT_FALSE(same_bytes(a, c)) << g.name;
  }
}

TEST(SampleDeterminism, ThreadCountDoesNotChangeTheCloud) {
  const int saved = thread_count();
  set_thread_count(1);
  const Cloud one = sample_stone_tool(tool(), opts(20000, 3, 0.2));
  const Cloud patch_one = sample_bspline_patch(opts(20000, 3));
  set_thread_count(2);
  const Cloud two = sample_stone_tool(tool(), opts(20000, 3, 0.2));
  const Cloud patch_two = sample_bspline_patch(opts(20000, 3));
  set_thread_count(saved);
  EXPECT_TRUE(same_bytes(one, two));
  EXPECT_TRUE(same_bytes(patch_one, patch_two));
}

TEST(SampleDeterminism, StoneToolConstructionDependsOnSeedOnly) {
  const StoneTool a = make_stone_tool(2);
  const StoneTool &b = tool(2), &c = tool(3);
  ASSERT_EQ(a.scars.size(), b.scars.size());
  for (std::size_t i = 0; i < a.scars.size(); ++i) {
    EXPECT_EQ(a.scars[i].centre, b.scars[i].centre);
    EXPECT_EQ(a.scars[i].radius, b.scars[i].radius);
  }
  EXPECT_NE(a.scars.front().centre, c.scars.front().centre);
}

TEST(SampleDeterminism, RngIsTheReferenceSequence) {
  // splitmix64 from 0: the published first output; uniform() stays in [0, 1).
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xe220a8397b1dcdafull);
  Rng rng(42);
  for (int i = 0; i < 1000; ++i) {
    const double u = rng.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_LT(rng.below(7), 7u);
  }
}

TEST(SampleCount, PointCountIsHonouredExactly) {
  for (std::size_t n : {std::size_t(1), kSampleBlock - 1, kSampleBlock, kSampleBlock + 1, std::size_t(10007)}) {
    for (const Generator& g : generators()) {
      const Cloud c = g.make(opts(n));
      EXPECT_EQ(c.size(), n) << g.name;
      EXPECT_EQ(c.normals.size(), n) << g.name;
      EXPECT_NO_THROW(c.validate()) << g.name;
    }
  }
  EXPECT_TRUE(sample_sphere(1, opts(10, 1, 0, false)).normals.empty());
}

// ------------------------------------------------------------------------------------------------
// Analytic shapes

TEST(SampleAnalytic, PointsAndNormalsAreExact) {
  const std::size_t n = 20000;
  const double tol = 1e-5;  // float storage of coordinates of size <= 4
  {
    const Cloud c = sample_plane(4, 3, opts(n));
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(c.points[i].z(), 0.f);
      EXPECT_LE(std::abs(c.points[i].x()), 2.f);
      EXPECT_LE(std::abs(c.points[i].y()), 1.5f);
      EXPECT_EQ(c.normals[i], Vec3f(0, 0, 1));
    }
  }
  {
    const Cloud c = sample_sphere(2, opts(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
      EXPECT_NEAR(p.norm(), 2, tol);
      EXPECT_NEAR((nn - p / 2).norm(), 0, tol);
    }
  }
  {
    const Cloud c = sample_cylinder(2, 5, opts(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
      EXPECT_NEAR(std::hypot(p.x(), p.y()), 2, tol);
      EXPECT_LE(std::abs(p.z()), 2.5 + tol);
      EXPECT_NEAR((nn - Vec3d(p.x(), p.y(), 0) / 2).norm(), 0, tol);
    }
  }
  {
    const Cloud c = sample_torus(3, 1, opts(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
      const double ring = std::hypot(p.x(), p.y());
      EXPECT_NEAR(std::hypot(ring - 3, p.z()), 1, tol);
      const Vec3d tube_centre(3 * p.x() / ring, 3 * p.y() / ring, 0);
      EXPECT_NEAR((nn - (p - tube_centre)).norm(), 0, tol);
    }
  }
  {
    const Cloud c = sample_saddle(1, opts(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
      EXPECT_NEAR(p.z(), 0.5 * (p.x() * p.x() - p.y() * p.y()), tol);
      EXPECT_NEAR((nn - Vec3d(-p.x(), p.y(), 1).normalized()).norm(), 0, tol);
    }
  }
  {
    const Cloud c = sample_box(Vec3d(3, 2, 1), opts(n));
    const ScalarField* face = c.field("face");
    ASSERT_NE(face, nullptr);
    const Vec3d half(1.5, 1, 0.5);
    for (std::size_t i = 0; i < n; ++i) {
      const int f = static_cast<int>(face->values[i]), axis = f / 2;
      const double side = f % 2 ? 1 : -1;
      const Vec3d p = c.world(i);
      EXPECT_EQ(p[axis], side * half[axis]);
      for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(p[k]), half[k]);
      Vec3f expected = Vec3f::Zero();
      expected[axis] = static_cast<float>(side);
      EXPECT_EQ(c.normals[i], expected);
    }
  }
}

TEST(SampleAnalytic, NoiseIsBoundedWithTheUniformVarianceAndMovesAlongTheNormal) {
  const std::size_t n = 100000;
  const double r = 0.5, radius = 10;
  const Cloud clean = sample_sphere(radius, opts(n, 9, 0));
  const Cloud noisy = sample_sphere(radius, opts(n, 9, r));
  double sum = 0, sum2 = 0, worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = noisy.world(i).norm() - radius;
    sum += d;
    sum2 += d * d;
    worst = std::max(worst, std::abs(d));
    // Same seed: the same surface point, moved along its exact normal.
    const Vec3d move = noisy.world(i) - clean.world(i);
    EXPECT_NEAR((move - move.dot(clean.normals[i].cast<double>()) * clean.normals[i].cast<double>()).norm(), 0, 1e-5);
    EXPECT_EQ(noisy.normals[i], clean.normals[i]);
  }
  EXPECT_LE(worst, r + 1e-5);
  EXPECT_GT(worst, 0.99 * r);
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0, 5 * std::sqrt(r * r / 3 / n));
  EXPECT_NEAR(var, r * r / 3, 0.02 * r * r / 3);
}

TEST(SampleAnalytic, GaussianNoiseHasItsSigmaAndKeepsTheSurfacePoints) {
  const std::size_t n = 200000;
  const double sigma = 0.05, radius = 2;
  SampleOptions o = opts(n, 9, sigma);
  o.noise_model = NoiseModel::gaussian;
  const Cloud gauss = sample_sphere(radius, o);
  const Cloud uniform = sample_sphere(radius, opts(n, 9, sigma));
  double sum = 0, sum2 = 0;
  std::size_t beyond2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = gauss.world(i).norm() - radius;
    sum += d;
    sum2 += d * d;
    beyond2 += std::abs(d) > 2 * sigma;
    // The same surface point under either model: the same normal.
    EXPECT_EQ(gauss.normals[i], uniform.normals[i]);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0, 5 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 0.01 * sigma);       // the estimate's own sd: 0.16%
  expect_fraction(beyond2, n, 0.0455003, 5);  // 2 (1 - Phi(2))
}

TEST(SampleAnalytic, NormalQuantileIsExact) {
  EXPECT_EQ(normal_quantile(0.5), 0);
  EXPECT_NEAR(normal_quantile(0.975), 1.9599639845400536, 1e-14);
  EXPECT_NEAR(normal_quantile(0.8413447460685429), 1, 1e-13);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-12);
  EXPECT_NEAR(normal_quantile(0x1p-54), -8.292361075813595, 1e-12);
  // Symmetric where 1 - p is exact.
  for (double p : {0x1p-40, 0x1p-20, 0.125, 0.375}) EXPECT_EQ(normal_quantile(1 - p), -normal_quantile(p)) << p;
  EXPECT_EQ(normal_quantile(0), -HUGE_VAL);
  EXPECT_EQ(normal_quantile(1), HUGE_VAL);
}

TEST(SampleAnalytic, SphereAndTorusAreAreaUniform) {
  const std::size_t n = 200000;
  {
    // Archimedes: equal-height bands of a sphere have equal area.
    const Cloud c = sample_sphere(1, opts(n, 2, 0, false));
    std::vector<std::size_t> bands(10, 0);
    for (const Vec3f& p : c.points) ++bands[std::min(9, static_cast<int>((p.z() + 1) * 5))];
    for (std::size_t b : bands) expect_fraction(b, n, 0.1);
  }
  {
    // Outer half of a torus (cos v > 0): (pi R + 2 r) / (2 pi R) of the area.
    const double R = 3, r = 1;
    const Cloud c = sample_torus(R, r, opts(n, 2, 0, false));
    std::size_t outer = 0;
    for (const Vec3f& p : c.points) outer += std::hypot(p.x(), p.y()) > R;
    expect_fraction(outer, n, (M_PI * R + 2 * r) / (2 * M_PI * R));
  }
  {
    // Saddle: the central quarter square [-h/2, h/2]^2 against a fine midpoint-rule area.
    const double h = 1;
    auto area = [](double a) {
      double s = 0;
      const int m = 400;
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
          const double x = -a + 2 * a * (i + 0.5) / m, y = -a + 2 * a * (j + 0.5) / m;
          s += std::sqrt(1 + x * x + y * y);
        }
      return s * 4 * a * a / (m * m);
    };
    const Cloud c = sample_saddle(h, opts(n, 2, 0, false));
    std::size_t inner = 0;
    for (const Vec3f& p : c.points) inner += std::abs(p.x()) < 0.5 * h && std::abs(p.y()) < 0.5 * h;
    expect_fraction(inner, n, area(0.5 * h) / area(h));
  }
  {
    // Box faces in proportion to their areas (3x2, 3x1, 2x1).
    const Cloud c = sample_box(Vec3d(3, 2, 1), opts(n, 2, 0, false));
    std::vector<std::size_t> faces(6, 0);
    for (float f : c.field("face")->values) ++faces[static_cast<std::size_t>(f)];
    const double total = 2 * (2 + 3 + 6);
    const double area[6] = {2, 2, 3, 3, 6, 6};
    for (int f = 0; f < 6; ++f) expect_fraction(faces[f], n, area[f] / total);
  }
}

// ------------------------------------------------------------------------------------------------
// B-spline patch

namespace {

// Clamped uniform cubic B-spline with n control points: Greville abscissae and the blossom
// (polar form) of u^2, so that x = 2u - 1 and x^2 are reproduced exactly.
std::vector<double> knots(int n) {
  std::vector<double> k(n + 4);
  for (int i = 0; i < n + 4; ++i) k[i] = std::clamp(i - 3, 0, n - 3) / double(n - 3);
  return k;
}

// The saddle z = (x^2 - y^2)/2 on x, y in [-1, 1] as an exact bicubic patch (x = 2u - 1, y = 2v - 1).
BSplinePatch saddle_patch(int n) {
  const std::vector<double> t = knots(n);
  std::vector<double> lin(n), sq(n);
  for (int i = 0; i < n; ++i) {
    const double a = t[i + 1], b = t[i + 2], c = t[i + 3];
    const double g1 = (a + b + c) / 3, g2 = (a * b + a * c + b * c) / 3;  // blossoms of u, u^2
    lin[i] = 2 * g1 - 1;
    sq[i] = 4 * g2 - 4 * g1 + 1;  // (2u - 1)^2
  }
  std::vector<Vec3d> net(n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) net[j * n + i] = Vec3d(lin[i], lin[j], 0.5 * (sq[i] - sq[j]));
  return BSplinePatch(net, n, n);
}

}  // namespace

TEST(SampleBSpline, ReproducesAnExactSaddleWithItsCurvatureAndRayHits) {
  const BSplinePatch patch = saddle_patch(6);
  for (double u : {0.0, 0.13, 0.5, 0.77, 1.0})
    for (double v : {0.0, 0.31, 0.5, 1.0}) {
      const Vec3d p = patch.point(u, v);
      const double x = 2 * u - 1, y = 2 * v - 1;
      EXPECT_NEAR((p - Vec3d(x, y, 0.5 * (x * x - y * y))).norm(), 0, 1e-13);
      const PatchDerivatives d = patch.derivatives(u, v);
      EXPECT_NEAR((d.su - Vec3d(2, 0, 2 * x)).norm(), 0, 1e-12);
      EXPECT_NEAR((d.sv - Vec3d(0, 2, -2 * y)).norm(), 0, 1e-12);
      EXPECT_NEAR((d.suu - Vec3d(0, 0, 4)).norm(), 0, 1e-11);
      EXPECT_NEAR(d.suv.norm(), 0, 1e-11);
      EXPECT_NEAR((d.svv - Vec3d(0, 0, -4)).norm(), 0, 1e-11);
    }
  // At the origin the normal is +z and the surface bends towards it along x: k = -1 along x
  // (concave seen from the normal's side), +1 along y.
  const PatchCurvature k = patch.curvature(0.5, 0.5);
  EXPECT_NEAR(k.k1, 1, 1e-12);
  EXPECT_NEAR(k.k2, -1, 1e-12);
  EXPECT_NEAR(std::abs(k.d1.y()), 1, 1e-12);
  EXPECT_NEAR(std::abs(k.d2.x()), 1, 1e-12);
  EXPECT_NEAR((patch.normal(0.5, 0.5) - Vec3d::UnitZ()).norm(), 0, 1e-12);
  // Vertical lines hit at z = (x^2 - y^2)/2.
  for (double x : {-0.9, -0.2, 0.0, 0.45, 0.99})
    for (double y : {-0.7, 0.1, 0.8}) {
      const auto hit = patch.intersect_line(Vec3d(x, y, 5), Vec3d(0, 0, -2));
      ASSERT_TRUE(hit.has_value()) << x << " " << y;
      EXPECT_NEAR((hit->point - Vec3d(x, y, 0.5 * (x * x - y * y))).norm(), 0, 1e-10);
      EXPECT_NEAR(hit->t, (5 - hit->point.z()) / 2, 1e-10);  // |n| = 2: t is in units of n
      EXPECT_FALSE(patch.intersect_ray(Vec3d(x, y, 5), Vec3d(0, 0, 1)).has_value());
    }
  EXPECT_FALSE(patch.intersect_line(Vec3d(1.5, 0, 5), Vec3d(0, 0, 1)).has_value());  // outside the domain
  EXPECT_FALSE(patch.intersect_line(Vec3d(0, 0, 5), Vec3d(1, 0, 0)).has_value());    // parallel, above
  // Curvature by finite differences of the normal along the principal direction, elsewhere.
  const double u = 0.3, v = 0.65, h = 1e-5;
  const PatchCurvature c = patch.curvature(u, v);
  const PatchDerivatives d = patch.derivatives(u, v);
  Eigen::Matrix<double, 3, 2> J;
  J << d.su, d.sv;
  const Eigen::Vector2d duv = J.colPivHouseholderQr().solve(c.d1);
  const Vec3d dn = (patch.normal(u + h * duv.x(), v + h * duv.y()) - patch.normal(u - h * duv.x(), v - h * duv.y())) / (2 * h);
  // Rodrigues with convex-positive curvature: the normal turns along d1 as dn = k1 d1.
  EXPECT_NEAR(dn.dot(c.d1), c.k1, 1e-5);
  EXPECT_NEAR(dn.cross(c.d1).norm(), 0, 1e-5);
}

TEST(SampleBSpline, PaperSurfaceHasTheStatedBoxAndIsDoublyCurved) {
  const BSplinePatch& patch = paper_test_surface();
  const Box3d& box = patch.bounding_box();
  EXPECT_NEAR(box.extent().x(), 246, 1e-6);
  EXPECT_NEAR(box.extent().y(), 38, 1e-6);
  EXPECT_NEAR(box.extent().z(), 102, 1e-6);
  EXPECT_NEAR(box.min.norm(), 0, 1e-6);
  // An independent dense grid agrees within 0.5 mm (and never leaves the box).
  Box3d grid;
  for (int i = 0; i <= 300; ++i)
    for (int j = 0; j <= 300; ++j) {
      const Vec3d p = patch.point(i / 300.0, j / 300.0);
      grid.min = grid.min.cwiseMin(p);
      grid.max = grid.max.cwiseMax(p);
    }
  EXPECT_LE((grid.min - box.min).cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LE((grid.max - box.max).cwiseAbs().maxCoeff(), 0.5);
  EXPECT_GE((grid.min - box.min).minCoeff(), -1e-9);
  EXPECT_LE((grid.max - box.max).maxCoeff(), 1e-9);
  // Non-developable: Gaussian curvature clearly non-zero, convex (both positive) with the -y normal.
  for (double u : {0.2, 0.5, 0.8})
    for (double v : {0.2, 0.5, 0.8}) {
      const PatchCurvature k = patch.curvature(u, v);
      EXPECT_GT(k.k2, 1e-3) << u << " " << v;
      EXPECT_LT(patch.normal(u, v).y(), 0);
    }
  // The rejection bound holds.
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 200; ++j) EXPECT_LE(patch.area_element(i / 200.0, j / 200.0), patch.max_area_element());
}

TEST(SampleBSpline, SamplesAreOnThePatchAndAreaUniform) {
  const BSplinePatch& patch = paper_test_surface();
  const std::size_t n = 100000;
  const PatchSamples s = sample_bspline_patch_with_params(patch, opts(n, 4));
  const Cloud plain = sample_bspline_patch(opts(n, 4));
  EXPECT_TRUE(same_bytes(s.cloud, plain));
  std::size_t left = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(s.exact[i], patch.point(s.uv[i].x(), s.uv[i].y()));
    EXPECT_LE((s.cloud.world(i) - s.exact[i]).norm(), 3e-5);  // float rounding only
    left += s.uv[i].x() < 0.5;
  }
  // Independent of the stored parameters: closest-point Newton from the float points.
  for (std::size_t i = 0; i < n; i += 997) EXPECT_LT(patch.closest_point(s.cloud.world(i)).distance, 3e-5);
  // Area of u < 0.5 by midpoint rule.
  double a_left = 0, a_all = 0;
  const int m = 300;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = (i + 0.5) / m, e = patch.area_element(u, (j + 0.5) / m);
      a_all += e;
      if (u < 0.5) a_left += e;
    }
  EXPECT_NEAR(a_all / (m * m), patch.area(), 1e-3 * patch.area());
  expect_fraction(left, n, a_left / a_all, 5, 1e-3);
}

TEST(SampleBSpline, RayIntersectionReturnsTheSampledPoint) {
  const BSplinePatch& patch = paper_test_surface();
  const PatchSamples s = sample_bspline_patch_with_params(patch, opts(400, 11));
  Rng rng(5);
  int hits = 0;
  for (std::size_t i = 0; i < s.uv.size(); ++i) {
    const Vec3d p = s.exact[i], n = patch.normal(s.uv[i].x(), s.uv[i].y());
    const double h = rng.uniform(1, 10) * (rng.uniform() < 0.5 ? -1 : 1);
    const Vec3d q = p + h * n;
    const auto line = patch.intersect_line(q, -n);
    ASSERT_TRUE(line.has_value()) << i;
    EXPECT_LT((line->point - p).norm(), 1e-6) << i;
    EXPECT_NEAR(line->t, h, 1e-6);
    // The ray towards the surface hits it there too when it starts on the far side (h > 0).
    if (h > 0) {
      const auto ray = patch.intersect_ray(q, -n);
      ASSERT_TRUE(ray.has_value());
      EXPECT_LT((ray->point - p).norm(), 1e-6);
      ++hits;
    }
    // Closest point from a point near the surface is its foot point (curvature radius >> 1 mm).
    const PatchClosest c = patch.closest_point(p + 0.5 * n);
    const bool interior = s.uv[i].minCoeff() > 0.02 && s.uv[i].maxCoeff() < 0.98;
    if (interior) {
      EXPECT_LT((c.point - p).norm(), 1e-6) << i;
      EXPECT_NEAR(c.distance, 0.5, 1e-6);
    }
  }
  EXPECT_GT(hits, 100);
  // A line beside the patch misses.
  EXPECT_FALSE(patch.intersect_line(Vec3d(-50, 0, 50), Vec3d(0, 1, 0)).has_value());
  EXPECT_FALSE(patch.intersect_line(Vec3d(100, 0, 300), Vec3d(0, 1, 0)).has_value());
}

// ------------------------------------------------------------------------------------------------
// Shoe last

TEST(SampleShoeLast, DimensionsOnSurfaceAndOutwardNormals) {
  const ShoeLast& last = shoe_last();
  const Box3d box = last.bounding_box();
  EXPECT_NEAR(box.extent().x(), 270, 1);
  EXPECT_NEAR(box.extent().y(), 100, 5);
  EXPECT_NEAR(box.extent().z(), 115, 10);
  const std::size_t n = 50000;
  const Cloud c = sample_shoe_last(opts(n, 3));
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
    worst = std::max(worst, std::abs(last.implicit(p)));
    EXPECT_NEAR(nn.norm(), 1, 1e-6);
    EXPECT_GT((p - last.centre).dot(nn), 0);  // star-shaped: d . n > 0 everywhere
    // implicit() measures along the ray from the centre, so only its sign is a side test.
    EXPECT_GT(last.implicit(p + 0.01 * nn), 0);
    EXPECT_LT(last.implicit(p - 0.01 * nn), 0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(p[k], box.min[k] - 1e-4);
      EXPECT_LE(p[k], box.max[k] + 1e-4);
    }
  }
  EXPECT_LT(worst, 5e-5);  // float rounding of coordinates up to 150 mm
  // The exact normal is the gradient of the implicit function (central differences).
  for (std::size_t i = 0; i < n; i += 1001) {
    const Vec3d p = c.world(i);
    Vec3d g;
    for (int k = 0; k < 3; ++k) {
      Vec3d e = Vec3d::Zero();
      e[k] = 1e-5;
      g[k] = (last.implicit(p + e) - last.implicit(p - e)) / 2e-5;
    }
    EXPECT_LT((g.normalized() - last.normal_at(p)).norm(), 1e-6);
    EXPECT_LT((last.normal_at(p) - c.normals[i].cast<double>()).norm(), 1e-5);
  }
  // Narrow toe: the half-width 15 mm behind the toe tip is well below the ball's (x = 40).
  double toe = 0, ball = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d p = c.world(i);
    if (std::abs(p.x() - (box.max.x() - 15)) < 2) toe = std::max(toe, std::abs(p.y()));
    if (std::abs(p.x() - 40) < 2) ball = std::max(ball, std::abs(p.y()));
  }
  EXPECT_LT(toe, 0.6 * ball);
}

TEST(SampleShoeLast, AreaUniformAndProposalBoundHolds) {
  const ShoeLast& last = shoe_last();
  const DirectionProposal proposal = shoe_last_proposal(last);
  Rng rng(3);
  for (int k = 0; k < 100000; ++k) {
    const Vec3d d = uniform_unit_vector(rng);
    ASSERT_LE(last.area_element(d), proposal.bound_at(d)) << d.transpose();
  }
  // Share of the surface ahead of the centre (x > 0) by quadrature over directions.
  double ahead = 0, total = 0;
  const int nt = 200, np = 400;
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double t = M_PI * (i + 0.5) / nt, ph = 2 * M_PI * (j + 0.5) / np;
      const Vec3d d = ShoeLast::direction(t, ph);
      const double w = last.area_element(d) * std::sin(t);
      total += w;
      if (d.x() > 0) ahead += w;
    }
  // The featherline's sharp blend is under-resolved at 200 x 400 directions: 0.2% off area()'s 400 x 800.
  EXPECT_NEAR(total * (M_PI / nt) * (2 * M_PI / np), last.area(), 3e-3 * last.area());
  const std::size_t n = 100000;
  const Cloud c = sample_shoe_last(opts(n, 8, 0, false));
  std::size_t count = 0;
  for (const Vec3f& p : c.points) count += p.x() > last.centre.x();
  expect_fraction(count, n, ahead / total, 5, 1e-3);
}

// ------------------------------------------------------------------------------------------------
// Stone tool

TEST(SampleStoneTool, ConstructionHasVisibleScarsASharpEdgeAndAThickCore) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const StoneTool& t = tool(seed);
    const Box3d blank = t.blank_box();
    EXPECT_NEAR(blank.extent().x(), 120, 1e-9);
    EXPECT_NEAR(blank.extent().y(), 70, 1e-6);
    EXPECT_NEAR(blank.extent().z(), 25, 1e-6);
    EXPECT_GE(t.scars.size(), 24u) << seed;
    EXPECT_LE(t.scars.size(), 38u) << seed;
    int front = 0, back = 0;
    for (const StoneScar& s : t.scars) {
      EXPECT_GE(s.visible_area, 10) << seed;  // every scar is a visible facet
      EXPECT_GT(s.radius, 20);
      EXPECT_LT(s.radius, 61);
      EXPECT_LT(s.cap_cos, 1);
      (s.face > 0 ? front : back)++;
    }
    EXPECT_GE(front, 10);
    EXPECT_GE(back, 10);
    // The blank's rounded margin is gone everywhere: a sharp edge all round.
    for (int k = 0; k < 1000; ++k) {
      const double phi = 2 * M_PI * k / 1000;
      const Vec3d m = t.blank.point(Vec3d(std::cos(phi), std::sin(phi), 0));
      EXPECT_FALSE(t.inside(m - 1e-6 * m)) << seed << " " << phi;
    }
    // Material through the middle: at least half the blank's thickness is left.
    for (double x : {-30.0, 0.0, 30.0}) {
      const double top = t.blank.face_height(x, 0);
      int in = 0;
      const int m = 2000;
      for (int k = 0; k < m; ++k) in += t.inside(Vec3d(x, 0, -top + 2 * top * (k + 0.5) / m));
      EXPECT_GE(in, m / 2) << seed << " x=" << x;
    }
  }
}

TEST(SampleStoneTool, SamplesLieOnTheSolidsBoundaryWithOutwardNormals) {
  const StoneTool& t = tool();
  const std::size_t n = 100000;
  const Cloud c = sample_stone_tool(t, opts(n, 2));
  const ScalarField* prim = c.field("primitive");
  ASSERT_NE(prim, nullptr);
  std::size_t flips = 0, agree = 0;
  double worst = 0;
  std::vector<std::size_t> per(t.scars.size() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d p = c.world(i), nn = c.normals[i].cast<double>();
    const int pr = static_cast<int>(prim->values[i]);
    worst = std::max(worst, std::abs(t.residual(pr, p)));
    EXPECT_LE(t.implicit(p), 2e-5);
    EXPECT_NEAR(nn.norm(), 1, 1e-6);
    flips += t.inside(p - 1e-3 * nn) && !t.inside(p + 1e-3 * nn);
    agree += t.primitive_at(p) == pr;
    ++per[static_cast<std::size_t>(pr + 1)];
  }
  EXPECT_LT(worst, 2e-5);  // float rounding only
  // All but points within 1e-3 mm of a ridge (a fraction ~ length * 2e-3 / area) flip.
  EXPECT_GE(flips, n - n / 1000);
  EXPECT_GE(agree, n - n / 1000);
  // Density is uniform over the pieces: counts follow the areas.
  double total = t.cortex_area();
  for (const StoneScar& s : t.scars) total += s.visible_area;
  expect_fraction(per[0], n, t.cortex_area() / total, 5, 0.003);
  for (std::size_t k = 0; k < t.scars.size(); ++k) {
    EXPECT_GT(per[k + 1], 0u) << "scar " << k;
    expect_fraction(per[k + 1], n, t.scars[k].visible_area / total, 5, 0.003);
  }
  // Noise moves points off the surface by at most its amplitude, along the normal.
  const Cloud noisy = sample_stone_tool(t, opts(20000, 2, 0.4));
  const Cloud clean = sample_stone_tool(t, opts(20000, 2, 0));
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    const Vec3d move = noisy.world(i) - clean.world(i);
    EXPECT_LE(move.norm(), 0.4 + 1e-4);
    EXPECT_LT(move.cross(clean.normals[i].cast<double>()).norm(), 1e-4);
  }
}

TEST(SampleStoneTool, RidgesLieOnTwoPrimitivesOfTheFinalSurface) {
  const StoneTool& t = tool();
  const double step = 0.5;
  const std::vector<StoneRidge> ridges = stone_ridges(t, step);
  ASSERT_GT(ridges.size(), 30u);
  double outline = 0, total = 0;
  for (const StoneRidge& r : ridges) {
    ASSERT_GE(r.points.size(), 2u);
    EXPECT_LT(r.primitive_a, r.primitive_b);
    EXPECT_EQ(r.dihedral_deg.size(), r.points.size());
    if (r.closed) {
      EXPECT_EQ(r.points.front(), r.points.back());
    }
    total += r.length();
    if (r.outline) {
      outline += r.length();
      EXPECT_NE(r.primitive_a, StoneTool::kBlank);
    }
    for (std::size_t k = 0; k < r.points.size(); ++k) {
      const Vec3d& p = r.points[k];
      EXPECT_LT(std::abs(t.residual(r.primitive_a, p)), 1e-9);
      EXPECT_LT(std::abs(t.residual(r.primitive_b, p)), 1e-9);
      EXPECT_LT(std::abs(t.implicit(p)), 1e-9);  // on the final surface, not inside another ball
      EXPECT_GT(r.dihedral_deg[k], 0);
      EXPECT_LT(r.dihedral_deg[k], 180);
      if (k) {
        EXPECT_LE((p - r.points[k - 1]).norm(), step * (1 + 1e-6));
      }
    }
  }
  // The outline (front scar against back scar) runs round the tool: about its perimeter.
  EXPECT_GT(outline, 240);
  EXPECT_LT(outline, 340);
  EXPECT_GT(total, 3 * outline);
  const auto curves = ridge_curves(t, step);
  ASSERT_EQ(curves.size(), ridges.size());
  EXPECT_EQ(curves.front(), ridges.front().points);
  // Sampled points next to a ridge sit on one of its two primitives.
  const Cloud c = sample_stone_tool(t, opts(50000, 6));
  std::vector<std::vector<Vec3d>> lines;
  for (const StoneRidge& r : ridges) lines.push_back(r.points);
  const PolylineDistance dist(lines, 1.0);
  std::size_t near = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double d = dist.distance(c.world(i), 0.3);
    if (!std::isfinite(d)) continue;
    ++near;
  }
  // Points within 0.3 mm of a ridge: about 2 * 0.3 * length / area of them.
  double area = t.cortex_area();
  for (const StoneScar& s : t.scars) area += s.visible_area;
  EXPECT_NEAR(static_cast<double>(near) / c.size(), 0.6 * total / area, 0.25 * 0.6 * total / area);
}

TEST(SampleStoneTool, PolylineDistanceAgreesWithBruteForce) {
  Rng rng(12);
  std::vector<std::vector<Vec3d>> lines(5);
  for (auto& l : lines) {
    Vec3d p(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    for (int k = 0; k < 30; ++k) {
      l.push_back(p);
      p += Vec3d(rng.symmetric(), rng.symmetric(), rng.symmetric());
    }
  }
  const PolylineDistance dist(lines, 0.7);
  EXPECT_EQ(dist.segments(), 5u * 29u);
  for (int q = 0; q < 2000; ++q) {
    const Vec3d p(rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(-12, 12));
    const double brute = dist.distance(p), limit = rng.uniform(0.1, 3);
    const double grid = dist.distance(p, limit);
    if (brute <= limit) {
      EXPECT_NEAR(grid, brute, 1e-12);
    } else {
      EXPECT_TRUE(std::isinf(grid));
    }
  }
}

TEST(SampleStoneTool, BlankProposalBoundHolds) {
  const StoneTool& t = tool();
  const DirectionProposal proposal([&t](const Vec3d& d) { return t.blank.area_element(d); });
  Rng rng(4);
  for (int k = 0; k < 100000; ++k) {
    const Vec3d d = uniform_unit_vector(rng);
    ASSERT_LE(t.blank.area_element(d), proposal.bound_at(d));
  }
  // Every part of a scar sphere inside the blank lies in its cap.
  for (const StoneScar& s : t.scars)
    for (int k = 0; k < 20000; ++k) {
      const Vec3d d = uniform_unit_vector(rng);
      if (t.blank.implicit(s.centre + s.radius * d) < 0) {
        ASSERT_GE(d.dot(s.cap_axis), s.cap_cos);
      }
    }
}
