// Scanner noise measured and taken out (estimate/denoise.h), on surfaces known exactly: a sphere,
// a torus and a box, whose distance from any point is a formula.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/denoise.h>
#include "support/analytic.h"
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

using namespace cloudcurves;

namespace {

// Each point moved by a normal random offset of `sigma` along every axis (a scanner's noise is
// not only along the normal).
Cloud with_noise(Cloud cloud, double sigma, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<float> normal(0, static_cast<float>(sigma));
  for (Vec3f& p : cloud.points) p += Vec3f(normal(random), normal(random), normal(random));
  return cloud;
}

Cloud sphere(std::size_t n, std::uint64_t seed) {
  sample::SampleOptions o;
  o.points = n;
  o.seed = seed;
  return sample::sample_sphere(20, o);
}

double clean_spacing(const Cloud& cloud) {
  const KdTree tree(cloud);
  return median_spacing(tree);
}

// Distance from p (local frame of a box centred at the origin, half sizes h) to its surface.
double box_distance(const Vec3d& p, const Vec3d& h) {
  const Vec3d q = p.cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : -q.maxCoeff();
}

}  // namespace

TEST(NoiseSigma, MeasuresNoiseFromAThirdOfTheSpacingToTwice) {
  const Cloud clean = sphere(60000, 3);
  const double s = clean_spacing(clean);
  for (double ratio : {0.3, 1.0, 2.0}) {
    Cloud noisy = with_noise(clean, ratio * s, 4);
    const KdTree tree = index_cloud(noisy);
    const NoiseSigma n = noise_sigma(tree, median_spacing(tree));
    SCOPED_TRACE(ratio);
    // A 16-neighbour fit reads 0.6 of a noise of 2 spacings: the radius must follow the noise.
    EXPECT_NEAR(n.sigma, ratio * s, 0.1 * ratio * s) << n.rounds << " rounds, radius " << n.radius;
    EXPECT_GE(n.radius, 3.9 * n.sigma);
  }
}

TEST(NoiseSigma, ACleanCurvedSurfaceReadsAlmostNone) {
  sample::SampleOptions o;
  o.points = 40000;
  o.seed = 5;
  Cloud torus = sample::sample_torus(20, 6, o);
  const KdTree tree = index_cloud(torus);
  const double s = median_spacing(tree);
  EXPECT_LT(noise_sigma(tree, s).sigma, 0.05 * s);  // the quadric takes the curvature
}

TEST(NoiseSigma, BothFacesOfAThinSheetAreNotReadAsNoise) {
  // A plate 3.5 noise widths thick: the cylinder of the measurement holds both faces, and a fit
  // through both read half the thickness as noise (2.0 x the truth, measured); one face at a time
  // reads the noise.
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 8;
  const Cloud clean = sample::sample_box(Vec3d(60, 60, 1.4), o);
  const double s = clean_spacing(clean), sigma = 0.4;
  ASSERT_GT(sigma, 0.5 * s);  // noise well above the spacing's scale, as on a dense noisy scan
  Cloud noisy = with_noise(clean, sigma, 9);
  const KdTree tree = index_cloud(noisy);
  const NoiseSigma n = noise_sigma(tree, median_spacing(tree));
  EXPECT_NEAR(n.sigma, sigma, 0.15 * sigma) << n.rounds << " rounds, radius " << n.radius;
}

TEST(NoiseSigma, ScalesWithTheCloud) {
  Cloud small = with_noise(sphere(30000, 6), 0.3, 7);
  Cloud large = small;
  for (Vec3f& p : large.points) p *= 1000;
  const KdTree a = index_cloud(small), b = index_cloud(large);
  const double sa = noise_sigma(a, median_spacing(a)).sigma, sb = noise_sigma(b, median_spacing(b)).sigma;
  EXPECT_NEAR(sb / sa, 1000, 10);
}

TEST(DenoiseOnPlanes, TakesNoiseOffABoxAndKeepsItsEdgesSharp) {
  const Vec3d size(20, 16, 12), half = 0.5 * size;
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 8;
  const Cloud clean = sample::sample_box(size, o);
  const double s = clean_spacing(clean), sigma = s;
  Cloud noisy = with_noise(clean, sigma, 9);
  const KdTree tree = index_cloud(noisy);
  DenoiseOptions d;
  d.sigma = sigma;
  d.min_radius = 6 * s;  // as the feature pipeline sets it
  const std::vector<Vec3f> moved = denoise_on_planes(tree, d);
  ASSERT_EQ(moved.size(), noisy.size());
  double face_before = 0, face_after = 0, edge_after = 0;
  std::size_t faces = 0, edges = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const Vec3d p = noisy.origin + noisy.points[i].cast<double>(), q = noisy.origin + moved[i].cast<double>();
    const double edge = sample::box_edge_distance(p, half);
    const double after = box_distance(q, half);
    if (edge > 4 * sigma) {
      face_before += box_distance(p, half) * box_distance(p, half);
      face_after += after * after;
      ++faces;
    } else if (edge < sigma) {
      edge_after += after * after;
      ++edges;
    }
  }
  ASSERT_GT(faces, 20000u);
  ASSERT_GT(edges, 300u);
  const double before_rms = std::sqrt(face_before / faces), after_rms = std::sqrt(face_after / faces);
  EXPECT_NEAR(before_rms, sigma, 0.05 * sigma);
  // Over a disc of 6 spacings (about 35 points) the noise drops to 0.43 of itself on the faces;
  // within one noise width of an edge to 0.48: the reweighted plane settles on the point's own
  // face instead of cutting the corner, so the edge is not rounded off.
  EXPECT_LT(after_rms, 0.5 * sigma) << before_rms;
  EXPECT_LT(std::sqrt(edge_after / edges), 0.6 * sigma) << after_rms / sigma;
}

TEST(DenoiseOnPlanes, KeepsBothFacesOfASheetThinnerThanItsDisc) {
  // A slab 5 noise widths thick under noise of one spacing, denoised over a disc of 8: the disc
  // holds points of both faces. A plane started at the disc's mean would lie between them and pull
  // both faces into the middle; started at the point's own height it settles on its own face.
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 10;
  const Cloud probe = sample::sample_box(Vec3d(40, 40, 3), o);
  const double s = clean_spacing(probe);
  const Vec3d size(40, 40, 5 * s), half = 0.5 * size;
  const Cloud clean = sample::sample_box(size, o);
  const double sigma = clean_spacing(clean);
  const Cloud noisy = with_noise(clean, sigma, 11);
  const KdTree tree(noisy);  // in the clean cloud's order, so each point knows its face
  DenoiseOptions d;
  d.sigma = sigma;
  d.min_radius = 8 * sigma;
  const std::vector<Vec3f> moved = denoise_on_planes(tree, d);
  double before = 0, after = 0;
  std::size_t faces = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const Vec3d p = noisy.origin + noisy.points[i].cast<double>(), q = noisy.origin + moved[i].cast<double>();
    const Vec3d c = clean.origin + clean.points[i].cast<double>();
    if (std::abs(c.x()) > half.x() - 8 * sigma || std::abs(c.y()) > half.y() - 8 * sigma) continue;  // the faces only
    const double face = c.z() > 0 ? half.z() : -half.z();
    before += (p.z() - face) * (p.z() - face);
    after += (q.z() - face) * (q.z() - face);
    ++faces;
  }
  ASSERT_GT(faces, 40000u);
  EXPECT_NEAR(std::sqrt(before / faces), sigma, 0.05 * sigma);
  // 0.6 of the noise left (0.73 when the plane starts at the disc's mean, pulled towards the
  // other face; on a box's faces 0.43: the other face still weighs a little).
  EXPECT_LT(std::sqrt(after / faces), 0.67 * sigma);
}

TEST(DenoiseOnPlanes, TheSameForAnyThreadCountAndPose) {
  Cloud noisy = with_noise(sphere(20000, 10), 0.2, 11);
  const KdTree tree = index_cloud(noisy);
  DenoiseOptions d;
  d.sigma = 0.2;
  set_thread_count(1);
  const std::vector<Vec3f> one = denoise_on_planes(tree, d);
  set_thread_count(2);
  const std::vector<Vec3f> two = denoise_on_planes(tree, d);
  set_thread_count(0);
  EXPECT_EQ(one, two);

  const Eigen::Matrix3f rot = Eigen::Quaternionf(0.3f, -0.5f, 0.7f, 0.2f).normalized().toRotationMatrix();
  Cloud turned = noisy;
  for (Vec3f& p : turned.points) p = rot * p;
  const KdTree turned_tree(turned);
  const std::vector<Vec3f> moved = denoise_on_planes(turned_tree, d);
  double worst = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) worst = std::max(worst, static_cast<double>((moved[i] - rot * one[i]).norm()));
  EXPECT_LT(worst, 1e-3);  // float rounding of the rotated input only
}

TEST(DenoiseOnPlanes, RefusesBadOptions) {
  const Cloud c = sphere(2000, 12);
  const KdTree tree(c);
  DenoiseOptions d;
  EXPECT_THROW(denoise_on_planes(tree, d), Error);  // sigma 0
  d.sigma = NAN;
  EXPECT_THROW(denoise_on_planes(tree, d), Error);
  d.sigma = 0.1;
  d.radius_sigmas = 0;
  EXPECT_THROW(denoise_on_planes(tree, d), Error);
  d.radius_sigmas = 3.5;
  EXPECT_THROW(denoise_on_planes(tree, d, std::vector<std::uint8_t>(5, 0)), Error);
  EXPECT_THROW(noise_sigma(tree, 0), Error);
}
