// The feature lines' B-spline keeps the corners where two creases meet (features/line_smoothing.h).
#include <gtest/gtest.h>

#include <cloudcurves/spline/bspline.h>

#include <cmath>
#include <random>
#include <vector>

#include "features/line_smoothing.h"

namespace cloudcurves {
namespace {

using features_detail::find_corners;
using features_detail::LineCorners;
using features_detail::smooth_line;

// Distance from x to the polyline through `path`.
double distance_to_path(const Vec3d& x, const std::vector<Vec3d>& path) {
  double best = INFINITY;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec3d a = path[k - 1], ab = path[k] - a;
    const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - x).norm());
  }
  return best;
}

// Points every `step` along the path, none on its vertices but the ends (a scanned crease is
// sampled where the samples fall, not at its corners).
std::vector<Vec3d> samples_along(const std::vector<Vec3d>& path, double step, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, jitter);
  std::vector<Vec3d> out{path.front()};
  double carried = 0.37 * step;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec3d a = path[k - 1], d = path[k] - a;
    const double len = d.norm();
    for (double s = carried; s < len; s += step) {
      Vec3d p = a + d * (s / len);
      if (jitter > 0) p += Vec3d(noise(rng), noise(rng), noise(rng));
      out.push_back(p);
      carried = s + step - len;
    }
  }
  out.push_back(path.back());
  return out;
}

double max_distance(const std::vector<Vec3d>& line, const std::vector<Vec3d>& path) {
  double worst = 0;
  for (const Vec3d& p : line) worst = std::max(worst, distance_to_path(p, path));
  return worst;
}

TEST(LineSmoothing, ARightAngleStaysACornerOnTheCreases) {
  // Two creases of 30 meeting at a right angle, points every 2.5 (the line points' usual gap in
  // spacings), none at the corner itself.
  const std::vector<Vec3d> path{{-30, 0, 0}, {0, 0, 0}, {0, 30, 0}};
  const std::vector<Vec3d> q = samples_along(path, 2.5, 0, 1);
  const LineCorners corners{8, 30};
  ASSERT_EQ(find_corners(q, corners).size(), 1u);
  const auto kept = smooth_line(q, 4, corners);
  const auto plain = smooth_line(q, 4, LineCorners{});
  EXPECT_EQ(kept.corners, 1u);
  // The corner is where the two runs' lines meet: on the true corner, not at the nearest sample.
  double to_corner = INFINITY;
  for (const Vec3d& p : kept.polyline) to_corner = std::min(to_corner, p.norm());
  EXPECT_LT(to_corner, 1e-6);
  EXPECT_LT(max_distance(kept.polyline, path), 1e-6);
  // One smooth fit through the corner cuts it by more than a unit (a spacing).
  EXPECT_GT(max_distance(plain.polyline, path), 1.0);
}

TEST(LineSmoothing, TheJoinedSplineIsValidC0AtTheCornerAndIsThePolyline) {
  const std::vector<Vec3d> path{{0, 0, 0}, {20, 0, 0}, {20, 0, 20}, {40, 10, 20}};
  const std::vector<Vec3d> q = samples_along(path, 2.0, 0, 2);
  const auto s = smooth_line(q, 4, LineCorners{6, 45});
  ASSERT_EQ(s.corners, 2u);
  EXPECT_NO_THROW(validate(s.spline, "test"));
  EXPECT_EQ(s.spline.degree, 3);
  // Each corner is a knot of multiplicity 3 (= degree): the curve passes through that control point.
  int triple = 0;
  for (std::size_t k = 4; k + 4 < s.spline.knots.size();) {
    std::size_t m = 1;
    while (k + m < s.spline.knots.size() - 4 && s.spline.knots[k + m] == s.spline.knots[k]) ++m;
    if (m == 3) ++triple;
    EXPECT_LE(m, 3u);
    k += m;
  }
  EXPECT_EQ(triple, 2);
  EXPECT_EQ((evaluate(s.spline, s.spline.start()) - q.front()).norm(), 0.0);
  EXPECT_LT((evaluate(s.spline, s.spline.end()) - q.back()).norm(), 1e-9);
  // The polyline written is the spline's: every polyline point lies on it.
  for (const Vec3d& p : s.polyline) {
    double best = INFINITY;
    for (int k = 0; k <= 4000; ++k)
      best = std::min(best, (evaluate(s.spline, s.spline.start() + (s.spline.end() - s.spline.start()) * k / 4000) - p).norm());
    EXPECT_LT(best, 0.02);
  }
  EXPECT_LT(max_distance(s.polyline, path), 1e-6);
}

TEST(LineSmoothing, ACurvedCreaseAndAJitteredStraightOneHaveNoCorner) {
  // A circle of radius 20 turns by window / radius = 17 degrees across two chords of 6.
  std::vector<Vec3d> circle;
  for (int k = 0; k <= 50; ++k) {
    const double a = 2.5 * k / 20.0;
    circle.emplace_back(20 * std::cos(a), 20 * std::sin(a), 0);
  }
  EXPECT_TRUE(find_corners(circle, LineCorners{6, 30}).empty());
  const std::vector<Vec3d> straight = samples_along({{0, 0, 0}, {100, 0, 0}}, 2.5, 0.3, 3);
  EXPECT_TRUE(find_corners(straight, LineCorners{6, 30}).empty());
  // No window: never a corner, however sharp.
  EXPECT_TRUE(find_corners(samples_along({{-30, 0, 0}, {0, 0, 0}, {0, 30, 0}}, 2.5, 0, 1), LineCorners{}).empty());
}

TEST(LineSmoothing, AJitteredCornerIsStillOneCornerNearTheTrueOne) {
  const std::vector<Vec3d> path{{-30, 0, 0}, {0, 0, 0}, {0, 30, 0}};
  const std::vector<Vec3d> q = samples_along(path, 2.5, 0.15, 4);
  const auto s = smooth_line(q, 4, LineCorners{8, 30});
  ASSERT_EQ(s.corners, 1u);
  double to_corner = INFINITY;
  for (const Vec3d& p : s.polyline) to_corner = std::min(to_corner, p.norm());
  EXPECT_LT(to_corner, 0.5);
  EXPECT_LT(max_distance(s.polyline, path), 0.5);
}

TEST(LineSmoothing, FewOrRepeatedPointsAreHandled) {
  EXPECT_TRUE(smooth_line({}, 4, LineCorners{8, 30}).spline.empty());
  EXPECT_TRUE(smooth_line({Vec3d(1, 2, 3), Vec3d(1, 2, 3)}, 4, LineCorners{8, 30}).spline.empty());
  const auto two = smooth_line({Vec3d(0, 0, 0), Vec3d(0, 0, 0), Vec3d(3, 0, 0)}, 4, LineCorners{8, 30});
  ASSERT_FALSE(two.spline.empty());
  EXPECT_LT(max_distance(two.polyline, {{0, 0, 0}, {3, 0, 0}}), 1e-12);
  // A corner right next to another: a tight zigzag keeps a valid spline.
  const std::vector<Vec3d> zig{{0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {6, 3, 0}, {6, 6, 0}, {9, 6, 0}, {9, 9, 0}};
  const auto z = smooth_line(zig, 1, LineCorners{2, 30});
  ASSERT_FALSE(z.spline.empty());
  EXPECT_NO_THROW(validate(z.spline, "test"));
}

}  // namespace
}  // namespace cloudcurves
