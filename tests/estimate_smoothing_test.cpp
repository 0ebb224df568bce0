// Smoothing before the fit (estimate/smoothing.h, method.md B.3): what it removes, what it keeps,
// Taubin's lambda|mu against shrinkage, fixed points, bad options.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/smoothing.h>
#include "support/analytic.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::sampled;

struct Prepared {
  Indexed shape;
  KeptNeighbours kept;
  explicit Prepared(Cloud c) : shape(std::move(c)) {
    const NeighbourIndices nb = find_neighbours(*shape.tree, 30);
    kept = select_neighbours(shape.cloud.points, estimate_normals(shape.cloud.points, nb), nb, 35);
  }
};

double rms_z(const std::vector<Vec3f>& p) {
  double s = 0;
  for (const Vec3f& q : p) s += static_cast<double>(q.z()) * q.z();
  return std::sqrt(s / static_cast<double>(p.size()));
}

double mean_radius(const std::vector<Vec3f>& p) {
  double s = 0;
  for (const Vec3f& q : p) s += q.norm();
  return s / static_cast<double>(p.size());
}

TEST(Smoothing, RemovesNoiseFromAPlaneWithoutMovingIt) {
  // Noise 0.003 along z on a plane sampled at a spacing of about 0.0035.
  const Prepared p(sample::sample_plane(1, 1, sampled(20000, 3, 0.003)));
  const std::vector<Vec3f>& raw = p.shape.cloud.points;
  const std::vector<Vec3f> once = smooth_points(raw, p.kept, {1});
  const std::vector<Vec3f> five = smooth_points(raw, p.kept);
  EXPECT_LT(rms_z(once), 0.8 * rms_z(raw));
  EXPECT_LT(rms_z(five), 0.5 * rms_z(raw));
  EXPECT_LT(rms_z(five), rms_z(once));
  double mean_z = 0, drift = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    mean_z += five[i].z();
    drift = std::max(drift, static_cast<double>((five[i] - raw[i]).head<2>().norm()));
  }
  EXPECT_LT(std::abs(mean_z / raw.size()), 1e-4);
  EXPECT_LT(drift, 0.02);  // points move by a few spacings at most
}

TEST(Smoothing, TaubinDoesNotShrinkASphere) {
  const Prepared p(sample::sample_sphere(1, sampled(20000, 4, 0.004)));
  SmoothingOptions gauss;
  gauss.iterations = 10;
  SmoothingOptions taubin = gauss;
  taubin.method = SmoothingMethod::taubin;
  const double g = mean_radius(smooth_points(p.shape.cloud.points, p.kept, gauss));
  const double t = mean_radius(smooth_points(p.shape.cloud.points, p.kept, taubin));
  const double raw = mean_radius(p.shape.cloud.points);
  EXPECT_LT(g, raw - 1e-3);                     // Gaussian shrinks (about 0.15% here)
  EXPECT_LT(std::abs(t - raw), 0.1 * (raw - g));  // Taubin hardly at all
}

TEST(Smoothing, ZeroIterationsAndLonePointsStayPut) {
  const Prepared p(sample::sample_sphere(1, sampled(5000, 5, 0.01)));
  SmoothingOptions none;
  none.iterations = 0;
  EXPECT_EQ(smooth_points(p.shape.cloud.points, p.kept, none), p.shape.cloud.points);
  KeptNeighbours lonely = p.kept;  // point 0 keeps nobody
  const std::uint64_t drop = lonely.offsets[1];
  lonely.indices.erase(lonely.indices.begin(), lonely.indices.begin() + static_cast<std::ptrdiff_t>(drop));
  for (std::uint64_t& o : lonely.offsets) o = o >= drop ? o - drop : 0;
  lonely.spacing[0] = 0;
  EXPECT_EQ(smooth_points(p.shape.cloud.points, lonely)[0], p.shape.cloud.points[0]);
}

TEST(Smoothing, ThreadCountInvariantAndTinySigmaIsFinite) {
  const Prepared p(sample::sample_sphere(1, sampled(20000, 6, 0.01)));
  const int before = thread_count();
  set_thread_count(1);
  const std::vector<Vec3f> a = smooth_points(p.shape.cloud.points, p.kept);
  set_thread_count(2);
  const std::vector<Vec3f> b = smooth_points(p.shape.cloud.points, p.kept);
  set_thread_count(before);
  EXPECT_EQ(a, b);
  SmoothingOptions tiny;
  tiny.sigma_ratio = 1e-3;  // exp(-5e5): weights relative to the nearest keep the sum finite
  for (const Vec3f& q : smooth_points(p.shape.cloud.points, p.kept, tiny)) ASSERT_TRUE(q.allFinite());
}

TEST(Smoothing, BadOptionsThrow) {
  const Prepared p(sample::sample_sphere(1, sampled(2000, 7)));
  auto error = [&](auto edit) {
    SmoothingOptions o;
    edit(o);
    return test::error_of([&] { smooth_points(p.shape.cloud.points, p.kept, o); });
  };
  EXPECT_NE(error([](SmoothingOptions& o) { o.iterations = -2; }).find("iterations=-2"), std::string::npos);
  EXPECT_NE(error([](SmoothingOptions& o) { o.lambda = 0; }).find("lambda"), std::string::npos);
  EXPECT_NE(error([](SmoothingOptions& o) { o.lambda = 1; }).find("lambda"), std::string::npos);
  EXPECT_NE(error([](SmoothingOptions& o) { o.sigma_ratio = 0; }).find("sigma_ratio"), std::string::npos);
  EXPECT_NE(error([](SmoothingOptions& o) {
              o.method = SmoothingMethod::taubin;
              o.mu = -0.4;
            }).find("mu=-0.4"),
            std::string::npos);
  std::vector<Vec3f> fewer(p.shape.cloud.points.begin(), p.shape.cloud.points.end() - 1);
  EXPECT_NE(test::error_of([&] { smooth_points(fewer, p.kept); }).find("smooth_points"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
