// The corner fit of a line's cross-section (src/features/corner_profile.h): profiles of known
// shape, sampled along their length, with and without noise. A square-ended wall (two corners
// with vertical flanks, which no height profile over the point's plane can follow), a single
// crease, and a round: the pair found where it is, and only there.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "features/corner_profile.h"

using cloudcurves::features_detail::CornerFit;
using cloudcurves::features_detail::fit_corners;
using cloudcurves::features_detail::round_misfit;
using Eigen::Vector2d;

namespace {

// Points every `step` along the polyline `vertices`, moved by Gaussian noise of `sigma` (both
// coordinates) from a fixed seed.
std::vector<Vector2d> along(const std::vector<Vector2d>& vertices, double step, double sigma, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<Vector2d> out;
  for (std::size_t k = 0; k + 1 < vertices.size(); ++k) {
    const Vector2d a = vertices[k], b = vertices[k + 1];
    const int n = static_cast<int>(std::ceil((b - a).norm() / step));
    for (int i = 0; i < n; ++i) {
      const Vector2d p = a + (b - a) * (i / static_cast<double>(n));
      out.emplace_back(p + (sigma > 0 ? Vector2d(noise(rng), noise(rng)) : Vector2d::Zero()));
    }
  }
  out.push_back(vertices.back());
  return out;
}

// A wall `width` wide whose end face lies at h = 0, centred at `offset` across: flanks straight
// down to h = -depth.
std::vector<Vector2d> wall_end(double width, double offset, double depth = 10) {
  const double l = offset - width / 2, r = offset + width / 2;
  return {{l, -depth}, {l, 0}, {r, 0}, {r, -depth}};
}

}  // namespace

TEST(CornerProfile, ASquareWallEndGivesBothCorners) {
  for (const double offset : {0.0, 2.5}) {  // the line between the corners, or on one
    const std::vector<Vector2d> points = along(wall_end(5, offset), 0.25, 0);
    const CornerFit f = fit_corners(points, 12, 1.5);
    ASSERT_TRUE(f.found) << offset;
    EXPECT_NEAR(f.left.x(), offset - 2.5, 0.05) << offset;
    EXPECT_NEAR(f.right.x(), offset + 2.5, 0.05) << offset;
    EXPECT_NEAR(f.left.y(), 0, 0.05);
    EXPECT_NEAR(f.right.y(), 0, 0.05);
    EXPECT_NEAR(f.left_turn_deg, 90, 1);
    EXPECT_NEAR(f.right_turn_deg, 90, 1);
    // One corner leaves a whole flank unexplained; a round between the flanks misses both corners.
    EXPECT_LT(f.two_misfit, 0.01 * f.one_misfit);
    EXPECT_LT(f.two_misfit, 0.05 * round_misfit(points, f, 12, 1.5));
  }
}

TEST(CornerProfile, UnderNoiseTheCornersStayWithinTheNoise) {
  // Noise of 0.5 (a tenth of the wall), 6 samples per unit of profile: the corners within a
  // noise width, and the pair's gain over one corner and over a round far above chance (the land
  // split asks 13.8 noise variances).
  const double sigma = 0.5;
  const std::vector<Vector2d> points = along(wall_end(5, 0.5), 1.0 / 6, sigma);
  const CornerFit f = fit_corners(points, 12, 3 * sigma);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.left.x(), -2, sigma);
  EXPECT_NEAR(f.right.x(), 3, sigma);
  EXPECT_NEAR(f.left_turn_deg, 90, 15);
  EXPECT_NEAR(f.right_turn_deg, 90, 15);
  EXPECT_GT(f.one_misfit - f.two_misfit, 13.8 * sigma * sigma);
  EXPECT_GT(round_misfit(points, f, 12, 3 * sigma) - f.two_misfit, 13.8 * sigma * sigma);
}

TEST(CornerProfile, ASingleCreaseIsNoPair) {
  // A 90-degree edge at the line. Clean, no pair of corners fits it at all; under noise the pair
  // finds a second corner, but one that turns by little or gains no more than chance over the
  // single corner (the land split's tests).
  EXPECT_FALSE(fit_corners(along({{-10, -10}, {0, 0}, {10, -10}}, 0.25, 0), 12, 1.5).found);
  const double sigma = 0.5;
  int pairs = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const CornerFit f = fit_corners(along({{-10, -10}, {0, 0}, {10, -10}}, 1.0 / 6, sigma, seed), 12, 3 * sigma);
    if (!f.found) continue;
    ++pairs;
    const bool turns = f.left_turn_deg >= 20 && f.right_turn_deg >= 20;
    const bool gains = f.one_misfit - f.two_misfit >= 13.8 * sigma * sigma;
    EXPECT_FALSE(turns && gains) << "seed " << seed << ": turns " << f.left_turn_deg << " " << f.right_turn_deg
                                 << ", misfits " << f.one_misfit << " " << f.two_misfit;
  }
  EXPECT_GT(pairs, 0);  // the noisy profiles do give the pair something to fit
}

TEST(CornerProfile, ARoundFitsAsWellAsAPair) {
  // A fillet of radius 5 between faces at 45 degrees either side: the pair approximates it, a
  // round between the same flanks fits it better.
  std::vector<Vector2d> profile;
  const double r = 5, c = r * std::sqrt(2.0);  // circle centre at (0, -c), tangent to both faces
  const Vector2d centre(0, -c);
  const Vector2d tl = centre + r * Vector2d(-1, 1).normalized(), tr = centre + r * Vector2d(1, 1).normalized();
  profile.push_back(tl + 8 * Vector2d(-1, -1).normalized());
  for (int k = 0; k <= 36; ++k) {
    const double a = M_PI * (0.75 - 0.5 * k / 36);
    profile.push_back(centre + r * Vector2d(std::cos(a), std::sin(a)));
  }
  profile.push_back(tr + 8 * Vector2d(1, -1).normalized());
  const std::vector<Vector2d> points = along(profile, 0.2, 0);
  const CornerFit f = fit_corners(points, 12, 1.5);
  ASSERT_TRUE(f.found);
  const double round = round_misfit(points, f, 12, 1.5);
  EXPECT_LT(round, f.two_misfit) << round << " " << f.two_misfit;
}

TEST(CornerProfile, TooFewPointsFindNothing) {
  EXPECT_FALSE(fit_corners(along(wall_end(5, 0), 2, 0), 12, 1.5).found);
  EXPECT_FALSE(fit_corners({}, 12, 1.5).found);
  EXPECT_EQ(round_misfit({}, CornerFit{}, 12, 1.5), INFINITY);
}
