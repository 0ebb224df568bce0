// The fold test of the feature lines (features/face_turn.h): a line across which the surface
// turns no more than across the cloud's faces goes. Noise on a smooth face draws such lines; a
// crease, however shallow, folds. End to end through FeaturePipeline.
#include <cloudcurves/core/error.h>
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_pipeline.h>
#include "support/analytic.h"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "support/feature_extraction.h"

using namespace cloudcurves;
using test::extract;
using test::Extraction;
using test::length_where;
using test::sampled_spacing;
using test::with_noise;

namespace {

// Exact principal curvatures and directions of the open cylinder x^2 + y^2 = radius^2 (outward
// normal, convex: k1 = 1 / radius around the axis, k2 = 0 along it), as a FeatureInput.
struct CylinderField {
  std::vector<float> k1, k2, reach;
  std::vector<Vec3f> d1, d2;
  FeatureInput input;
  CylinderField(const Cloud& cloud, double radius, double spacing) {
    const std::size_t n = cloud.size();
    k1.assign(n, static_cast<float>(1 / radius));
    k2.assign(n, 0.f);
    reach.assign(n, static_cast<float>(3 * spacing));
    for (const Vec3f& p : cloud.points) {
      d1.push_back(Vec3f(-p.y(), p.x(), 0).normalized());
      d2.push_back(Vec3f::UnitZ());
    }
    input = {n, cloud.points.data(), k1.data(), k2.data(), d1.data(), d2.data(), reach.data()};
  }
};

}  // namespace

TEST(FaceTurn, TurnAcrossACylinderIsTheArcBetweenItsWindows) {
  // Each side plane fits an arc from 1.5 to 12 spacings away, whose normal lies at the arc's
  // middle: the planes turn by (1.5 + 12) spacings / radius, radians.
  sample::SampleOptions o;
  o.points = 40000;
  o.seed = 8;
  const double radius = 20;
  const Cloud cloud = sample::sample_cylinder(radius, 40, o);
  const double spacing = sampled_spacing(cloud);
  const CylinderField field(cloud, radius, spacing);
  const KdTree tree(cloud);
  std::vector<std::uint32_t> at;
  for (std::uint32_t i = 0; i < cloud.size(); i += 97)
    if (std::abs(cloud.points[i].z()) < 10) at.push_back(i);
  const std::vector<float> turn = turn_across(field.input, tree, spacing, at, test::crease_options(spacing));
  std::vector<float> sorted(turn);
  std::sort(sorted.begin(), sorted.end());
  ASSERT_TRUE(std::isfinite(sorted.back()));
  const double expected = 13.5 * spacing / radius * 180 / M_PI;
  EXPECT_NEAR(sorted[sorted.size() / 2], expected, 0.02 * expected);  // measured 6.38 against 6.42
  EXPECT_NEAR(sorted[sorted.size() / 10], expected, 0.15 * expected);
  EXPECT_NEAR(sorted[9 * sorted.size() / 10], expected, 0.15 * expected);
}

TEST(FaceTurn, TurnAcrossRefusesPointsOutsideTheInput) {
  sample::SampleOptions o;
  o.points = 2000;
  const Cloud cloud = sample::sample_cylinder(5, 10, o);
  const double spacing = sampled_spacing(cloud);
  const CylinderField field(cloud, 5, spacing);
  const KdTree tree(cloud);
  const std::vector<std::uint32_t> at = {0, static_cast<std::uint32_t>(cloud.size())};
  try {
    turn_across(field.input, tree, spacing, at, test::crease_options(spacing));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the input"), std::string::npos) << e.what();
  }
}

TEST(FaceTurn, NoiseOnACylinderDrawsNoFolds) {
  // An open cylinder 70 spacings round, noise of one spacing: what the denoising leaves draws
  // crest lines on the side, as strong as shallow aretes but folding no more than the side does.
  sample::SampleOptions o;
  o.points = 100000;
  o.seed = 5;
  const Cloud clean = sample::sample_cylinder(10, 30, o);
  const Cloud noisy = with_noise(clean, sampled_spacing(clean), 17);
  FeatureLineOptions kept;
  kept.face_turn_sigmas = 0;
  const Extraction before = extract(noisy, kept);
  const Extraction r = extract(noisy);
  const auto on_side = [&](const Vec3d& p) { return std::abs(p.z()) < 15 - 5 * r.spacing; };
  const double side_before = length_where(before, on_side), side = length_where(r, on_side);
  ASSERT_GT(side_before, 60.0);  // the noise lines are there to be removed (measured 99)
  EXPECT_LT(side, 0.5 * side_before) << side_before;  // measured 27
  EXPECT_GT(r.lines.report.flat_lines, 0u);
  EXPECT_EQ(before.lines.report.flat_lines, 0u);
  // The faces' turn was measured, on many points, and is a few degrees.
  const FaceTurn& t = r.lines.report.face_turn;
  EXPECT_GE(t.samples, 500u);  // measured 962: the threshold 14.8 degrees, the median 5.4
  EXPECT_GT(t.threshold_deg, t.median_deg);
  EXPECT_LT(t.threshold_deg, 45.0);
}

TEST(FaceTurn, CleanFlatFacesLeaveEveryEdge) {
  // A clean box: its faces turn by nothing, so nothing is flat and every line stays.
  sample::SampleOptions o;
  o.points = 40000;
  o.seed = 3;
  const Cloud box = sample::sample_box(Vec3d(40, 30, 20), o);
  FeatureLineOptions kept;
  kept.face_turn_sigmas = 0;
  const Extraction before = extract(box, kept);
  const Extraction r = extract(box);
  EXPECT_EQ(r.lines.report.flat_lines, 0u);
  EXPECT_EQ(r.lines.lines.size(), before.lines.lines.size());
  EXPECT_LT(r.lines.report.face_turn.threshold_deg, 1.0);
}

TEST(FaceTurn, ABoxWithNoiseKeepsItsEdges) {
  // The same box with noise of a spacing: its faces now turn by a few degrees (the threshold
  // measured 10.3), and the 12 edges, which turn by 90, all stay.
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 4;
  const Vec3d size(40, 30, 20);
  const Cloud clean = sample::sample_box(size, o);
  const double spacing = sampled_spacing(clean);
  const Cloud noisy = with_noise(clean, spacing, 23);
  FeatureLineOptions kept;
  kept.face_turn_sigmas = 0;
  const Extraction before = extract(noisy, kept);
  const Extraction r = extract(noisy);
  const auto near_edge = [&](const Vec3d& p) { return sample::box_edge_distance(p, size / 2) < 3 * spacing; };
  EXPECT_GE(length_where(r, near_edge), 0.98 * length_where(before, near_edge));
  EXPECT_GT(length_where(r, near_edge), 0.9 * 4 * (size.x() + size.y() + size.z()) / r.spacing);
  EXPECT_GT(r.lines.report.face_turn.threshold_deg, 1.0);
}

TEST(FaceTurn, BadSigmasAreRefused) {
  sample::SampleOptions o;
  o.points = 5000;
  const Cloud box = sample::sample_box(Vec3d(4, 3, 2), o);
  for (double bad : {-1.0, double(NAN), double(INFINITY)}) {
    FeatureLineOptions options;
    options.face_turn_sigmas = bad;
    try {
      extract(box, options);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("face_turn_sigmas"), std::string::npos) << e.what();
    }
  }
}
