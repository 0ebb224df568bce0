// Lines along the border of an open scan (src/features/open_border.h): surface on one side of
// them only. With noise the curvature fits there, on one-sided neighbourhoods, draw lines along
// the border that no fold is under; a thin sharp rim of a closed object, whose fitted normal can
// make it look one-sided too, keeps its line.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/features/feature_pipeline.h>
#include "support/analytic.h"
#include <gtest/gtest.h>

#include <cmath>

#include "features/open_border.h"
#include "support/feature_extraction.h"
#include "support/random_cloud.h"

using namespace cloudcurves;
using test::extract;
using test::Extraction;
using test::length_where;
using test::sampled_spacing;
using test::with_noise;

namespace {

// Points with exact normals, as a FeatureInput whose line runs along y at every point: d2 = y
// (the line), d1 = y x normal (across), so that d1 x d2 is the normal.
struct Field {  // moves keep the vectors' buffers, so `input` stays valid; copies would not
  Field() = default;
  Field(const Field&) = delete;
  Field(Field&&) = default;
  Cloud cloud;
  std::vector<float> k1, k2, reach;
  std::vector<Vec3f> d1, d2;
  FeatureInput input;
  void add(const Vec3f& p, const Vec3f& normal) {
    cloud.points.push_back(p);
    d2.push_back(Vec3f::UnitY());
    d1.push_back(Vec3f::UnitY().cross(normal).normalized());
  }
  void finish(double spacing) {
    const std::size_t n = cloud.size();
    k1.assign(n, 1.f);
    k2.assign(n, 0.f);
    reach.assign(n, static_cast<float>(3 * spacing));
    input = {n, cloud.points.data(), k1.data(), k2.data(), d1.data(), d2.data(), reach.data()};
  }
};

// A half-plane face x <= 0 at angle `tilt` about the y axis, from its border (x = 0) on: the
// point at distance s from the border is (-s cos tilt, y, s sin tilt), its normal
// (sin tilt, 0, cos tilt) times `side`. Random, about one point per square spacing.
void add_face(Field& f, double tilt, double side, double spacing, std::uint64_t seed) {
  test::Rng rng(seed);
  const float c = static_cast<float>(std::cos(tilt)), s = static_cast<float>(std::sin(tilt));
  for (int k = 0; k < 40 * 40; ++k) {
    const auto along = static_cast<float>(rng.uniform(0, 40 * spacing));
    const auto y = static_cast<float>(rng.uniform(-20 * spacing, 20 * spacing));
    f.add(Vec3f(-along * c, y, along * s), Vec3f(s, 0, c) * static_cast<float>(side));
  }
}

// The points of `f` within half a spacing of the y axis (the border or rim), |y| < 5 spacings.
// Rim points along the y axis, 0.9 spacings apart, with the given normal.
void add_rim(Field& f, const Vec3f& normal, double spacing) {
  for (int k = -5; k <= 5; ++k) f.add(Vec3f(0, static_cast<float>(k * 0.9 * spacing), 0), normal);
}

// The flat half-plane z = 0, x <= 0, its normal z.
Field half_plane(double spacing) {
  Field f;
  add_face(f, 0, 1, spacing, 3);
  f.finish(spacing);
  return f;
}

std::vector<std::uint32_t> at_rim(const Field& f, double spacing) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < f.cloud.size(); ++i) {
    const Vec3f& p = f.cloud.points[i];
    if (std::hypot(p.x(), p.z()) < 0.5 * spacing && std::abs(p.y()) < 5 * spacing) out.push_back(i);
  }
  return out;
}

std::size_t count_open(const Field& f, const std::vector<std::uint32_t>& at, double spacing) {
  const KdTree tree(f.cloud);
  std::size_t open = 0;
  const CrestOptions o = test::crease_options(spacing);
  for (std::uint8_t b : features_detail::at_open_border(f.input, tree, spacing, at, o)) open += b;
  return open;
}

}  // namespace

TEST(AtOpenBorder, AHalfPlaneEndsAndItsMiddleDoesNot) {
  const double spacing = 1;
  Field f = half_plane(spacing);
  const std::vector<std::uint32_t> rim = at_rim(f, spacing);
  ASSERT_GE(rim.size(), 3u);
  EXPECT_EQ(count_open(f, rim, spacing), rim.size());
  std::vector<std::uint32_t> middle;
  for (std::uint32_t i = 0; i < f.cloud.size(); ++i)
    if (std::abs(f.cloud.points[i].x() + 20) < 0.5 && std::abs(f.cloud.points[i].y()) < 5) middle.push_back(i);
  ASSERT_GE(middle.size(), 3u);
  EXPECT_EQ(count_open(f, middle, spacing), 0u);
}

TEST(AtOpenBorder, AThinWedgesRimIsNotABorder) {
  // Two faces meeting at 40 degrees, the rim points' normal square to the blade (z): the PCA
  // normal of a wedge sharper than a right angle. Across the line (x) one window is empty, the
  // other holds both faces, whose normals' mean has a length of sin 20 degrees.
  const double spacing = 1, half = 20 * M_PI / 180;
  Field wedge;
  add_face(wedge, half, 1, spacing, 5);
  add_face(wedge, -half, -1, spacing, 6);
  add_rim(wedge, Vec3f::UnitZ(), spacing);
  wedge.finish(spacing);
  const std::vector<std::uint32_t> rim = at_rim(wedge, spacing);
  ASSERT_GE(rim.size(), 11u);
  EXPECT_EQ(count_open(wedge, rim, spacing), 0u);
  // One of its faces alone, the same rim normal: a border.
  Field face;
  add_face(face, half, 1, spacing, 5);
  add_rim(face, Vec3f::UnitZ(), spacing);
  face.finish(spacing);
  const std::vector<std::uint32_t> face_rim = at_rim(face, spacing);
  EXPECT_EQ(count_open(face, face_rim, spacing), face_rim.size());
}

TEST(AtOpenBorder, ACreasePointBesideABorderIsNot) {
  // The half-plane's rim points leaning by 45 degrees, as the normals of a right-angled crease's
  // points do where a strip of the face beyond it is scanned but too narrow for a window.
  const double spacing = 1;
  Field f = half_plane(spacing);
  const std::vector<std::uint32_t> rim = at_rim(f, spacing);
  ASSERT_GE(rim.size(), 3u);
  const Vec3f leaning = Vec3f(1, 0, 1).normalized();
  for (std::uint32_t i : rim) f.d1[i] = Vec3f::UnitY().cross(leaning).normalized();
  EXPECT_EQ(count_open(f, rim, spacing), 0u);
}

TEST(AtOpenBorder, NoLineDirectionNoBorderAndBadIndicesAreRefused) {
  const double spacing = 1;
  Field f = half_plane(spacing);
  const std::vector<std::uint32_t> rim = at_rim(f, spacing);
  ASSERT_FALSE(rim.empty());
  for (std::uint32_t i : rim) f.d2[i] = Vec3f::Constant(NAN);
  EXPECT_EQ(count_open(f, rim, spacing), 0u);
  const KdTree tree(f.cloud);
  try {
    features_detail::at_open_border(f.input, tree, spacing, {static_cast<std::uint32_t>(f.cloud.size())},
                                    test::crease_options(spacing));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the input"), std::string::npos) << e.what();
  }
}

namespace {

// An open box: a box's four sides and its bottom, the top left open. Its eight edges are creases;
// the rim of the top is a border.
Cloud open_box(const Vec3d& size, std::size_t points, std::uint64_t seed) {
  sample::SampleOptions o;
  o.points = points;
  o.seed = seed;
  Cloud box = sample::sample_box(size, o);
  Cloud out;
  out.origin = box.origin;
  const double top = size.z() / 2 - 1e-4 * size.z();
  for (const Vec3f& p : box.points)
    if (box.origin.z() + p.z() < top) out.points.push_back(p);
  return out;
}

// Distance from p to the box's eight edges that are creases (not the top rim).
double crease_distance(const Vec3d& p, const Vec3d& half) {
  double best = INFINITY;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const double z = std::clamp(p.z(), -half.z(), half.z());
      best = std::min(best, (p - Vec3d(sx * half.x(), sy * half.y(), z)).norm());  // vertical edges
    }
  for (double s : {-1.0, 1.0}) {
    const double x = std::clamp(p.x(), -half.x(), half.x()), y = std::clamp(p.y(), -half.y(), half.y());
    best = std::min(best, (p - Vec3d(x, s * half.y(), -half.z())).norm());  // bottom edges
    best = std::min(best, (p - Vec3d(s * half.x(), y, -half.z())).norm());
  }
  return best;
}

}  // namespace

TEST(OpenBorders, ANoisyOpenBoxKeepsItsEdgesAndLosesItsRim) {
  const Vec3d size(40, 30, 20), half = size / 2;
  const Cloud clean = open_box(size, 60000, 4);
  const double spacing = sampled_spacing(clean);
  const Cloud noisy = with_noise(clean, 0.5 * spacing, 29);
  FeatureLineOptions kept;
  kept.drop_open_borders = false;
  const Extraction before = extract(noisy, kept);
  const Extraction r = extract(noisy);
  const auto on_crease = [&](const Vec3d& p) { return crease_distance(p, half) < 3 * spacing; };
  const auto elsewhere = [&](const Vec3d& p) { return !on_crease(p); };
  const double edges = (4 * size.z() + 2 * size.x() + 2 * size.y()) / r.spacing;
  EXPECT_GT(length_where(r, on_crease), 0.9 * edges);  // measured 1728 spacings of 1582
  EXPECT_GE(length_where(r, on_crease), 0.98 * length_where(before, on_crease));  // 1732 before
  ASSERT_GT(length_where(before, elsewhere), 0.05 * edges);  // the rim's lines: 296 spacings
  EXPECT_LT(length_where(r, elsewhere), 0.2 * length_where(before, elsewhere));  // 28 left
  EXPECT_GT(r.lines.report.border_lines, 0u);
  EXPECT_EQ(before.lines.report.border_lines, 0u);
}

TEST(OpenBorders, ANoisyFoldedPatchDrawsItsFoldOnly) {
  // A 60 x 30 patch folded by 30 degrees along x = 0: one crease across its middle.
  sample::SampleOptions o;
  o.points = 20000;
  o.seed = 12;
  Cloud patch = sample::sample_plane(60, 30, o);
  const float c = static_cast<float>(std::cos(15 * M_PI / 180)), s = static_cast<float>(std::sin(15 * M_PI / 180));
  const Vec3d origin = patch.origin;
  patch.origin = Vec3d::Zero();
  for (Vec3f& p : patch.points) {
    const Vec3f w = p + origin.cast<float>();
    p = Vec3f(w.x() * c, w.y(), -std::abs(w.x()) * s);
  }
  const double spacing = sampled_spacing(patch);
  const Cloud noisy = with_noise(patch, 0.3 * spacing, 31);
  FeatureLineOptions kept;
  kept.drop_open_borders = false;
  const Extraction before = extract(noisy, kept);
  const Extraction r = extract(noisy);
  const auto on_fold = [&](const Vec3d& p) { return std::abs(p.x()) < 3 * spacing; };
  const auto elsewhere = [&](const Vec3d& p) { return !on_fold(p); };
  EXPECT_GT(length_where(r, on_fold), 0.85 * 30 / r.spacing);  // measured 226 of 215 spacings
  ASSERT_GT(length_where(before, elsewhere), 20.0);              // the border's lines: 304
  EXPECT_LT(length_where(r, elsewhere), 0.2 * length_where(before, elsewhere));  // 1.6 left
}

TEST(OpenBorders, ANoisyOpenPlaneDrawsNothing) {
  // A flat 60 x 30 patch with noise of 0.3 spacing: no fold anywhere, so no line; without the test
  // its border draws some.
  sample::SampleOptions o;
  o.points = 20000;
  o.seed = 14;
  const Cloud plane = sample::sample_plane(60, 30, o);
  const Cloud noisy = with_noise(plane, 0.3 * sampled_spacing(plane), 37);
  FeatureLineOptions kept;
  kept.drop_open_borders = false;
  const Extraction before = extract(noisy, kept);
  const Extraction r = extract(noisy);
  ASSERT_FALSE(before.lines.lines.empty()) << "no border lines to remove";
  EXPECT_TRUE(r.lines.lines.empty()) << r.lines.lines.size() << " lines of " << before.lines.lines.size();
}

TEST(OpenBorders, TheSameLinesForAnyThreadCount) {
  const Cloud clean = open_box(Vec3d(40, 30, 20), 30000, 6);
  const Cloud noisy = with_noise(clean, 0.5 * sampled_spacing(clean), 41);
  set_thread_count(1);
  const Extraction one = extract(noisy);
  set_thread_count(2);
  const Extraction two = extract(noisy);
  set_thread_count(0);
  EXPECT_GT(one.lines.report.border_lines, 0u);
  EXPECT_EQ(one.lines.report.border_lines, two.lines.report.border_lines);
  ASSERT_EQ(one.lines.lines.size(), two.lines.lines.size());
  for (std::size_t i = 0; i < one.lines.lines.size(); ++i) {
    EXPECT_EQ(one.lines.lines[i].points, two.lines.lines[i].points);
    EXPECT_EQ(one.lines.lines[i].polyline, two.lines.lines[i].polyline);
  }
}
