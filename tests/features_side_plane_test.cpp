// The plane fitted beside a line point (features/side_plane.h) is the plane of the face next to
// the line, also where that face is narrower than the window: a flange's rim between two square
// edges, the face beside a chamfer.
#include <gtest/gtest.h>

#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cmath>
#include <random>
#include <vector>

#include "features/side_plane.h"

namespace cloudcurves {
namespace {

using features_detail::side_plane;
using features_detail::SideWindow;

// A plate's rim seen from its edge at the origin (spacing 1, the edge along x): the rim face
// z = 0 for y in [0, rim], the plate's far face y = rim below it, and the near face y = 0
// below the edge. Points on a jittered grid, with Gaussian noise along each face's normal.
std::vector<Vec3f> plate_rim(double rim, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::normal_distribution<double> off(0, noise > 0 ? noise : 1);
  const auto n = [&] { return noise > 0 ? off(rng) : 0.0; };
  std::vector<Vec3f> out;
  for (double x = -15; x <= 15; x += 1)
    for (double s = 0.5; s < 30; s += 1) {
      const double a = x + jitter(rng), b = s + jitter(rng);
      if (b < rim) out.emplace_back(a, b, n());                  // the rim face
      out.emplace_back(a, rim + n(), -b);                        // the far face
      out.emplace_back(a, n(), -b);                              // the near face
    }
  return out;
}

double angle_deg(const Vec3d& a, const Vec3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}

struct Fitted {
  LocalPlane plain, nearest;
};

// The planes on the rim's side (+y) of the edge point: the whole window's and the nearest face's.
Fitted fit_beside_edge(const std::vector<Vec3f>& points, double noise) {
  FeatureInput input;
  input.size = points.size();
  input.positions = points.data();
  SideWindow w;
  w.q = Vec3d::Zero();
  w.t = Vec3d::UnitX();
  w.u = Vec3d::UnitY();
  w.gap = 1.5;
  w.width = 12;
  w.along = 4;
  std::vector<Neighbour> found;
  for (std::uint32_t i = 0; i < points.size(); ++i)
    if (points[i].squaredNorm() <= 144.f) found.push_back({i, points[i].squaredNorm()});
  Fitted f;
  EXPECT_TRUE(side_plane(input, found, w, 1, f.plain));
  w.seed_width = 0.5 * (w.width - w.gap);
  w.inlier = 0.5 + noise;
  EXPECT_TRUE(side_plane(input, found, w, 1, f.nearest));
  return f;
}

TEST(SidePlane, NarrowRimGivesItsOwnPlaneNotTheWindows) {
  // A rim 8 spacings wide: the window (12 across, radius 12) also holds the far face's top.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Fitted f = fit_beside_edge(plate_rim(8, 0, seed), 0);
    EXPECT_GT(angle_deg(f.plain.fit.normal, Vec3d::UnitZ()), 30.0);  // the fit the placement had
    // Only the far face's points within the inlier band of the corner join (they tilt it a little).
    EXPECT_LT(angle_deg(f.nearest.fit.normal, Vec3d::UnitZ()), 2.0) << "seed " << seed;
    EXPECT_LT(std::abs(f.nearest.centroid.z()), 0.1);
  }
}

TEST(SidePlane, NarrowRimWithNoiseGivesItsOwnPlane) {
  // Noise of half a spacing, as a denoised scan keeps: a noisy point of the far face can fall
  // into the nearer half of the window; the refit leaves it out.
  const double noise = 0.5;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Fitted f = fit_beside_edge(plate_rim(8, noise, seed), noise);
    EXPECT_GT(angle_deg(f.plain.fit.normal, Vec3d::UnitZ()), 30.0);
    // The noise alone tilts a plane over the rim's ~60 points by about 2 degrees (one sigma).
    EXPECT_LT(angle_deg(f.nearest.fit.normal, Vec3d::UnitZ()), 6.0) << "seed " << seed;
  }
}

TEST(SidePlane, WideFaceKeepsThePlainFit) {
  // A rim wider than the window: nothing beyond the face, so both fits are the face's plane.
  const Fitted f = fit_beside_edge(plate_rim(40, 0.2, 3), 0.2);
  EXPECT_LT(angle_deg(f.plain.fit.normal, Vec3d::UnitZ()), 1.0);
  EXPECT_LT(angle_deg(f.nearest.fit.normal, f.plain.fit.normal), 1.0);
}

}  // namespace
}  // namespace cloudcurves
