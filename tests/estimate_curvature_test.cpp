// Principal curvatures and directions (estimate/curvature.h, method.md B.1-B.4) against shapes with
// exact answers, invariances (scale, rigid motion, point order, thread count), the pipeline
// against its stages, and degenerate input.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include "support/analytic.h"
#include <cloudcurves/sample/random.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::quantile;
using test::sampled;

CurvatureOptions no_smoothing() {
  CurvatureOptions o;
  o.smoothing.iterations = 0;
  return o;
}

// The per-point values of the points with status ok.
struct Values {
  std::vector<double> k1, k2, mean;
  std::size_t ok = 0;
};
Values values(const CurvatureField& f, const std::function<bool(std::size_t)>& use = nullptr) {
  Values v;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.status[i] != PointStatus::ok || (use && !use(i))) continue;
    ++v.ok;
    v.k1.push_back(f.k1[i]);
    v.k2.push_back(f.k2[i]);
    v.mean.push_back(0.5 * (f.k1[i] + f.k2[i]));
  }
  return v;
}

double max_abs_error(const std::vector<double>& v, double expected) {
  double e = 0;
  for (double x : v) e = std::max(e, std::abs(x - expected));
  return e;
}

const Indexed& sphere() {  // radius 2, 20k points, noise-free
  static const Indexed s(sample::sample_sphere(2.0, sampled(20000, 3)));
  return s;
}

TEST(Curvature, SphereIsWithinTwoPercentEverywhereWithoutSmoothing) {
  const CurvatureField f = estimate_curvature(sphere().cloud, *sphere().tree, no_smoothing());
  const Values v = values(f);
  ASSERT_EQ(v.ok, f.size());
  EXPECT_LE(max_abs_error(v.k1, 0.5), 0.02 * 0.5);
  EXPECT_LE(max_abs_error(v.k2, 0.5), 0.02 * 0.5);
  for (std::size_t i = 0; i < f.size(); ++i) ASSERT_GE(f.k1[i], f.k2[i]);
}

TEST(Curvature, SphereWithDefaultSmoothingIsBiasedButCentred) {
  // Laplacian smoothing of a noise-free irregular sampling moves points off the sphere by
  // amounts that depend on each point's stencil (docs/curvature.md): per point that is several
  // percent of curvature at this density, so only the centre of the distribution holds.
  const CurvatureField f = estimate_curvature(sphere().cloud, *sphere().tree);
  const Values v = values(f);
  ASSERT_EQ(v.ok, f.size());
  EXPECT_NEAR(quantile(v.mean, 0.5), 0.5, 0.06 * 0.5);
  EXPECT_NEAR(quantile(v.k2, 0.5), 0.5, 0.04 * 0.5);
  EXPECT_GT(quantile(v.k2, 0.01), 0.0);  // convex almost everywhere
  CurvatureOptions taubin;
  taubin.smoothing.method = SmoothingMethod::taubin;
  const Values t = values(estimate_curvature(sphere().cloud, *sphere().tree, taubin));
  EXPECT_NEAR(quantile(t.mean, 0.5), 0.5, 0.02 * 0.5);  // Taubin does not shrink
}

TEST(Curvature, NoisySphereNeedsTheSmoothing) {
  // Noise of 0.2 x the mean spacing along the normal.
  const Indexed s(sample::sample_sphere(2.0, sampled(20000, 5, 0.005)));
  CurvatureOptions paper;  // method.md B.3's 5 iterations, whatever the noise
  paper.adaptive_smoothing = false;
  CurvatureOptions none = no_smoothing();
  none.adaptive_smoothing = false;
  const Values rough = values(estimate_curvature(s.cloud, *s.tree, none));
  const Values smooth = values(estimate_curvature(s.cloud, *s.tree, paper));
  auto spread = [](const Values& v) { return quantile(v.mean, 0.9) - quantile(v.mean, 0.1); };
  EXPECT_LT(spread(smooth), 0.4 * spread(rough));  // measured 0.33
  EXPECT_NEAR(quantile(smooth.mean, 0.5), 0.5, 0.06 * 0.5);
}

TEST(Curvature, CylinderValuesAndDirections) {
  // Radius 1, z in [-2, 2]; points within 0.5 of the open ends are left out (one-sided fits).
  const Indexed c(sample::sample_cylinder(1.0, 4.0, sampled(30000, 7)));
  const CurvatureField f = estimate_curvature(c.cloud, *c.tree, no_smoothing());
  std::size_t used = 0, bad_value = 0, bad_direction = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3f& p = c.cloud.points[i];
    if (std::abs(p.z()) > 1.5) continue;
    ASSERT_EQ(f.status[i], PointStatus::ok) << i;
    ++used;
    if (std::abs(f.k1[i] - 1.0) > 0.02 || std::abs(f.k2[i]) > 0.02) ++bad_value;
    // d1 around the circumference (perpendicular to the axis and to the radius), d2 along z.
    const Vec3f around = Vec3f(-p.y(), p.x(), 0).normalized();
    if (std::abs(f.d1[i].dot(around)) < 0.99 || std::abs(f.d2[i].z()) < 0.99) ++bad_direction;
    ASSERT_NEAR(f.d1[i].cross(f.d2[i]).dot(f.normals[i]), 1.0, 1e-5);
  }
  EXPECT_GT(used, 20000u);
  EXPECT_LE(bad_value, used / 100) << "of " << used;
  EXPECT_LE(bad_direction, used / 100) << "of " << used;
}

TEST(Curvature, SaddleSignsAndDirectionsAtTheOrigin) {
  // z = (x^2 - y^2)/2 with the normal up (+z: the ambiguous-patch rule of orient_normals). Along
  // y the surface bends away from the normal (convex, +1), along x towards it (-1).
  const Indexed s(sample::sample_saddle(0.5, sampled(40000, 9)));
  const CurvatureField f = estimate_curvature(s.cloud, *s.tree, no_smoothing());
  EXPECT_EQ(f.ambiguous_components, 1u);
  int near = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3f& p = s.cloud.points[i];
    if (p.head<2>().norm() > 0.03) continue;
    ++near;
    ASSERT_EQ(f.status[i], PointStatus::ok);
    EXPECT_GT(f.normals[i].z(), 0.99f);
    EXPECT_NEAR(f.k1[i], 1.0, 0.05) << i;
    EXPECT_NEAR(f.k2[i], -1.0, 0.05) << i;
    EXPECT_GT(std::abs(f.d1[i].y()), 0.99f) << i;
    EXPECT_GT(std::abs(f.d2[i].x()), 0.99f) << i;
  }
  EXPECT_GT(near, 20);
}

TEST(Curvature, PlaneGivesExactZerosAndATiltedPlaneNearZeros) {
  const Indexed p(sample::sample_plane(2.0, 2.0, sampled(20000, 11)));
  const CurvatureField f = estimate_curvature(p.cloud, *p.tree);  // smoothing keeps z = 0 exactly
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(f.status[i], PointStatus::ok);
    ASSERT_EQ(f.k1[i], 0.f) << i;
    ASSERT_EQ(f.k2[i], 0.f) << i;
    ASSERT_EQ(std::abs(f.normals[i].z()), 1.f);
  }
  Cloud tilted = sample::sample_plane(2.0, 2.0, sampled(20000, 11));
  const Eigen::Matrix3f r = Eigen::AngleAxisf(0.7f, Vec3f(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3f& q : tilted.points) q = r * q;
  const Indexed t(std::move(tilted));
  const CurvatureField g = estimate_curvature(t.cloud, *t.tree);
  // Float rounding of the rotated coordinates (1e-7) over neighbourhoods of ~0.02: noise of
  // order 1e-7 / 0.02^2 = 3e-4 (median 1e-5). At the patch's edge, with 3 or 4 kept neighbours on
  // one side, the fit amplifies it up to ~0.02 (a radius 50 x the patch).
  const Values inner = values(g, [&](std::size_t i) { return (r.transpose() * t.cloud.points[i]).head<2>().norm() < 0.9f; });
  const Values all = values(g);
  EXPECT_EQ(all.ok, g.size());
  EXPECT_LT(quantile(all.k1, 0.5), 1e-4);
  EXPECT_LT(std::max(max_abs_error(inner.k1, 0), max_abs_error(inner.k2, 0)), 2e-3);
  EXPECT_LT(std::max(max_abs_error(all.k1, 0), max_abs_error(all.k2, 0)), 0.05);
}

TEST(Curvature, NoiseRatioMeasuresNoiseNotCurvature) {
  // A clean sphere reads as clean (its curvature is fitted away), so it is not smoothed; noise
  // along the normal reads as its RMS over the spacing.
  const Indexed clean(sample::sample_sphere(2.0, sampled(20000, 5)));
  const CurvatureField c = estimate_curvature(clean.cloud, *clean.tree);
  EXPECT_LT(c.noise_ratio, 0.02);
  EXPECT_EQ(c.smoothing_iterations, 0);
  const Indexed noisy(sample::sample_sphere(2.0, sampled(20000, 5, 0.03)));  // +-0.03 uniform: RMS 0.017
  const CurvatureField n = estimate_curvature(noisy.cloud, *noisy.tree);
  const double spacing = median_spacing(*noisy.tree);
  EXPECT_NEAR(n.noise_ratio, 0.03 / std::sqrt(3.0) / spacing, 0.35 * 0.03 / std::sqrt(3.0) / spacing);
  EXPECT_EQ(n.smoothing_iterations, smoothing_for_noise(n.noise_ratio));
  EXPECT_GT(n.smoothing_iterations, 0);
  EXPECT_EQ(smoothing_for_noise(0), 0);
  EXPECT_EQ(smoothing_for_noise(0.1), 1);
  EXPECT_EQ(smoothing_for_noise(3), 5);
}

TEST(Curvature, TorusGaussBonnet) {
  // The integral of the Gaussian curvature over a torus is 0; over the outer half it is +4 pi.
  const double R = 3, r = 1, area = 4 * M_PI * M_PI * R * r;
  const Indexed t(sample::sample_torus(R, r, sampled(40000, 13)));
  const CurvatureField f = estimate_curvature(t.cloud, *t.tree, no_smoothing());
  double total = 0, outer = 0, magnitude = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(f.status[i], PointStatus::ok);
    const double K = static_cast<double>(f.k1[i]) * f.k2[i] * area / f.size();
    total += K;
    magnitude += std::abs(K);
    if (t.cloud.points[i].head<2>().norm() > R) outer += K;
  }
  EXPECT_LT(std::abs(total), 0.01 * magnitude);
  EXPECT_NEAR(outer, 4 * M_PI, 0.02 * 4 * M_PI);
}

TEST(Curvature, ScalingDividesCurvature) {
  const Indexed t(sample::sample_torus(3, 1, sampled(20000, 15)));
  const CurvatureField f = estimate_curvature(t.cloud, *t.tree);
  for (float s : {8.f, 3.f}) {
    Cloud scaled = t.cloud;  // same order, so the indices correspond
    for (Vec3f& q : scaled.points) q *= s;
    const KdTree tree(scaled);
    const CurvatureField g = estimate_curvature(scaled, tree);
    double worst = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      ASSERT_EQ(g.status[i], f.status[i]);
      worst = std::max(worst, static_cast<double>(std::abs(g.k1[i] * s - f.k1[i]) + std::abs(g.k2[i] * s - f.k2[i])));
    }
    // A power of two scales every float exactly; 3 rounds each coordinate once.
    if (s == 8.f) {
      EXPECT_EQ(worst, 0.0);
    } else {
      EXPECT_LT(worst, 0.01);
    }
  }
}

TEST(Curvature, RigidMotionAndPointOrderChangeNothingBeyondRounding) {
  const Cloud source = sample::sample_torus(3, 1, sampled(20000, 17));
  const Indexed a{Cloud(source)};
  Cloud moved = source;
  const Eigen::Matrix3f r = Eigen::AngleAxisf(1.1f, Vec3f(-2, 1, 5).normalized()).toRotationMatrix();
  const Vec3f shift(40, -25, 7);
  for (Vec3f& q : moved.points) q = r * q + shift;
  std::reverse(moved.points.begin(), moved.points.end());  // another point order too
  const Indexed b(std::move(moved));
  const CurvatureField fa = estimate_curvature(a.cloud, *a.tree);
  const CurvatureField fb = estimate_curvature(b.cloud, *b.tree);
  // Map b's points to a's by their source index.
  const std::size_t n = source.size();
  std::vector<std::size_t> in_a(n), in_b(n);
  for (std::size_t i = 0; i < n; ++i) {
    in_a[a.cloud.input_order[i]] = i;
    in_b[n - 1 - b.cloud.input_order[i]] = i;
  }
  std::vector<double> diff;
  int directions_off = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t i = in_a[s], j = in_b[s];
    ASSERT_EQ(fa.status[i], PointStatus::ok);
    ASSERT_EQ(fb.status[j], PointStatus::ok);
    diff.push_back(std::abs(fa.k1[i] - fb.k1[j]) + std::abs(fa.k2[i] - fb.k2[j]));
    EXPECT_GT((r * fa.normals[i]).dot(fb.normals[j]), 0.999f);
    if (fa.k1[i] - fa.k2[i] > 0.2 && std::abs((r * fa.d1[i]).dot(fb.d1[j])) < 0.99) ++directions_off;
  }
  // Rounding of the moved coordinates (1e-7 relative to |p| ~ 45) is amplified by the local fit;
  // curvatures here are 0.25 to 1.
  EXPECT_LT(quantile(diff, 0.5), 1e-3);
  EXPECT_LT(quantile(diff, 0.99), 2e-2);
  EXPECT_LT(directions_off, static_cast<int>(n / 1000));
}

void expect_same_bits(const CurvatureField& a, const CurvatureField& b) {
  ASSERT_EQ(a.size(), b.size());
  const std::size_t n = a.size();
  EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(), n * sizeof(Vec3f)), 0);
  EXPECT_EQ(std::memcmp(a.k1.data(), b.k1.data(), n * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.k2.data(), b.k2.data(), n * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.d1.data(), b.d1.data(), n * sizeof(Vec3f)), 0);
  EXPECT_EQ(std::memcmp(a.d2.data(), b.d2.data(), n * sizeof(Vec3f)), 0);
  EXPECT_EQ(std::memcmp(a.smoothed.data(), b.smoothed.data(), n * sizeof(Vec3f)), 0);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.kept.offsets, b.kept.offsets);
  EXPECT_EQ(a.kept.indices, b.kept.indices);
  EXPECT_EQ(std::memcmp(a.kept.spacing.data(), b.kept.spacing.data(), n * sizeof(float)), 0);
}

TEST(Curvature, ResultsDoNotDependOnTheThreadCount) {
  const Indexed t(sample::sample_torus(3, 1, sampled(30000, 19, 0.01)));
  const int before = thread_count();
  set_thread_count(1);
  const CurvatureField one = estimate_curvature(t.cloud, *t.tree);
  set_thread_count(2);
  const CurvatureField two = estimate_curvature(t.cloud, *t.tree);
  set_thread_count(5);
  const CurvatureField five = estimate_curvature(t.cloud, *t.tree);
  set_thread_count(before);
  expect_same_bits(one, two);
  expect_same_bits(one, five);
}

TEST(Curvature, ANeighbourTableFoundBeforeGivesTheSameField) {
  // The feature pipeline hands over the table its stray test used (30 neighbours a row): the
  // same field as the estimate's own query, also when the estimate takes fewer neighbours.
  const Indexed t(sample::sample_torus(3, 1, sampled(20000, 23, 0.01)));
  for (int m : {30, 24}) {
    CurvatureOptions o;
    o.neighbours = m;
    SCOPED_TRACE(m);
    expect_same_bits(estimate_curvature(t.cloud, *t.tree, o), estimate_curvature(t.cloud, *t.tree, o, find_neighbours(*t.tree, 30)));
  }
  CurvatureOptions wide;
  wide.neighbours = 40;
  EXPECT_THROW(estimate_curvature(t.cloud, *t.tree, wide, find_neighbours(*t.tree, 30)), Error);
}

TEST(Curvature, PipelineEqualsItsStages) {
  const Indexed t(sample::sample_torus(3, 1, sampled(20000, 21, 0.01)));
  CurvatureOptions o;
  o.neighbours = 24;
  o.select_angle_deg = 30;
  o.smoothing.iterations = 3;
  o.adaptive_smoothing = false;
  const CurvatureField f = estimate_curvature(t.cloud, *t.tree, o);
  const NeighbourIndices nb = find_neighbours(*t.tree, 24);
  std::vector<Vec3f> normals = estimate_normals(t.cloud.points, nb);
  const KeptNeighbours kept = select_neighbours(t.cloud.points, normals, nb, 30);
  CurvatureField g;
  g.smoothed = smooth_points(t.cloud.points, kept, o.smoothing);
  g.normals = refine_normals(g.smoothed, nb, normals);
  orient_normals(g.smoothed, g.normals, kept, {}, nullptr, {}, t.tree.get());  // rays meet the cloud itself
  PrincipalCurvatures pc = fit_curvature(g.smoothed, g.normals, kept);
  g.k1 = pc.k1;
  g.k2 = pc.k2;
  g.d1 = pc.d1;
  g.d2 = pc.d2;
  g.status = pc.status;
  g.kept = kept;
  expect_same_bits(f, g);
}

TEST(Curvature, DuplicatedPointsChangeLittle) {
  Cloud twice = sample::sample_sphere(2.0, sampled(10000, 23));
  const std::size_t n = twice.size();
  for (std::size_t i = 0; i < n; ++i) twice.points.push_back(twice.points[i]);
  const Indexed d(std::move(twice));
  const CurvatureField f = estimate_curvature(d.cloud, *d.tree, no_smoothing());
  const Values v = values(f);
  EXPECT_EQ(v.ok, f.size());
  // A duplicate has no direction, so it is never a kept neighbour.
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t m = 0; m < f.kept.count(i); ++m)
      ASSERT_NE(d.cloud.points[f.kept.row(i)[m]], d.cloud.points[i]);
  EXPECT_LT(quantile(v.k1, 0.99), 0.5 * 1.05);
  EXPECT_GT(quantile(v.k2, 0.01), 0.5 * 0.95);
}

TEST(Curvature, CollinearAndCoincidentCloudsAreDegenerateNotErrors) {
  Cloud line;
  for (int i = 0; i < 200; ++i) line.points.emplace_back(0.1f * i, 0.2f * i, -0.05f * i);
  const Indexed l(std::move(line));
  const CurvatureField f = estimate_curvature(l.cloud, *l.tree);
  EXPECT_EQ(f.count(PointStatus::degenerate_normal), f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_TRUE(std::isnan(f.k1[i]) && std::isnan(f.k2[i]) && std::isnan(f.normals[i].x()) && std::isnan(f.d1[i].x()));
    EXPECT_EQ(f.kept.count(i), 0u);
  }
  Cloud same;
  same.points.assign(100, Vec3f(1, 2, 3));
  const Indexed c(std::move(same));
  EXPECT_EQ(estimate_curvature(c.cloud, *c.tree).count(PointStatus::degenerate_normal), 100u);
}

TEST(Curvature, TooFewKeptNeighboursIsAStatus) {
  // A square grid, M = 4, alpha = 100 degrees: an interior point's 4 nearest lie at 90 degree
  // steps, so after the first only the opposite one is 100 degrees from it: 2 kept, fewer than the
  // fit's 3.
  Cloud grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid.points.emplace_back(static_cast<float>(i), static_cast<float>(j), 0.f);
  const Indexed g(std::move(grid));
  CurvatureOptions o;
  o.neighbours = 4;
  o.select_angle_deg = 100;
  const CurvatureField f = estimate_curvature(g.cloud, *g.tree, o);
  int interior = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3f& p = g.cloud.points[i];
    if (p.x() < 1 || p.y() < 1 || p.x() > 18 || p.y() > 18) continue;
    ++interior;
    EXPECT_EQ(f.kept.count(i), 2u);
    EXPECT_EQ(f.status[i], PointStatus::too_few_neighbours);
    EXPECT_TRUE(std::isnan(f.k1[i]));
    EXPECT_FALSE(std::isnan(f.normals[i].z()));  // the normal itself is fine
  }
  EXPECT_EQ(interior, 18 * 18);
}

TEST(Curvature, BadInputThrowsNamingTheArgument) {
  Cloud small;
  for (int i = 0; i < 30; ++i) small.points.emplace_back(static_cast<float>(i % 5), static_cast<float>(i / 5), 0.f);
  const Indexed s(std::move(small));
  const std::string few = test::error_of([&] { estimate_curvature(s.cloud, *s.tree); });
  EXPECT_NE(few.find("estimate_curvature: neighbours=30"), std::string::npos) << few;
  EXPECT_NE(few.find("has 30"), std::string::npos) << few;
  auto with = [&](auto edit) {
    CurvatureOptions o;
    o.neighbours = 10;
    edit(o);
    return test::error_of([&] { estimate_curvature(s.cloud, *s.tree, o); });
  };
  EXPECT_NE(with([](CurvatureOptions& o) { o.neighbours = 2; }).find("neighbours=2"), std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) { o.select_angle_deg = 180; }).find("select_angle_deg"), std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) { o.smoothing.lambda = 1.5; }).find("lambda"), std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) { o.smoothing.iterations = -1; }).find("iterations"), std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) {
              o.smoothing.method = SmoothingMethod::taubin;
              o.smoothing.mu = -0.2;
            }).find("mu"),
            std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) { o.fit.min_neighbours = 2; }).find("min_neighbours"), std::string::npos);
  EXPECT_NE(with([](CurvatureOptions& o) { o.orientation.method = OrientationMethod::input_normals; })
                .find("no normals"),
            std::string::npos);
  const Cloud other = s.cloud;
  EXPECT_NE(test::error_of([&] { estimate_curvature(other, *s.tree); }).find("another cloud"), std::string::npos);
  // NaN coordinates never reach the estimation: the tree refuses them.
  Cloud nan_cloud = s.cloud;
  nan_cloud.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(test::error_of([&] { index_cloud(nan_cloud); }).find("not finite"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
