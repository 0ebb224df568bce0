// Feature lines on shapes and conditions the method was not tuned on: a toothed gear (creases of
// both kinds between flat and curved faces), a plain cylinder (no lines), a thin lens and a thin
// sheet (orientation across a sharp rim), any pose, and stray points. The ground truth of the
// gear is its mesh's sharp edges, as in the crease benchmark.
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/outliers.h>
#include "support/analytic.h"
#include <cloudcurves/sample/mesh_sampler.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <numeric>
#include <random>

#include "support/crease_truth.h"

using namespace cloudcurves;

namespace {

// A bar along z whose cross-section is `profile` (star-shaped about the axis, anticlockwise),
// z in [-half_height, half_height], caps fanned from the axis.
TriangleMesh bar_mesh(const std::vector<Eigen::Vector2d>& profile, double half_height) {
  TriangleMesh m;
  const auto n = static_cast<std::uint32_t>(profile.size());
  for (double z : {-half_height, half_height})
    for (const auto& p : profile) m.vertices.emplace_back(p.x(), p.y(), z);
  m.vertices.emplace_back(0, 0, -half_height);
  m.vertices.emplace_back(0, 0, half_height);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t k1 = (k + 1) % n;
    m.triangles.push_back({k, k1, n + k1});
    m.triangles.push_back({k, n + k1, n + k});
    m.triangles.push_back({2 * n + 1, n + k, n + k1});
    m.triangles.push_back({2 * n, k1, k});
  }
  return m;
}

// A spur gear: `teeth` trapezoid teeth on a root circle (each root arc in 4 facets, so the root
// reads as a cylinder), extruded over z in [-half_height, half_height], caps fanned from the axis.
// `tip` is the tip land's share of the period (centred at 0.75 of it).
TriangleMesh gear_mesh(int teeth = 16, double root = 20, double tooth = 3, double half_height = 5, double tip = 0.3) {
  std::vector<Eigen::Vector2d> profile;
  const double period = 2 * M_PI / teeth;
  for (int i = 0; i < teeth; ++i) {
    const double a0 = i * period;
    for (int k = 0; k < 4; ++k) {  // root arc over 0.5 of the period
      const double a = a0 + 0.5 * period * k / 4;
      profile.emplace_back(root * std::cos(a), root * std::sin(a));
    }
    const double flank0 = a0 + 0.5 * period, tip0 = a0 + (0.75 - 0.5 * tip) * period, tip1 = a0 + (0.75 + 0.5 * tip) * period;
    profile.emplace_back(root * std::cos(flank0), root * std::sin(flank0));
    for (double a : {tip0, 0.5 * (tip0 + tip1), tip1}) profile.emplace_back((root + tooth) * std::cos(a), (root + tooth) * std::sin(a));
    profile.emplace_back(root * std::cos(a0 + period - 1e-9), root * std::sin(a0 + period - 1e-9));
  }
  return bar_mesh(profile, half_height);
}

// A biconvex lens: two spherical caps of radius `sphere`, `half_thickness` high each, meeting in
// a sharp rim (an edge angle of about 56 degrees for the defaults).
TriangleMesh lens_mesh(double sphere = 50, double half_thickness = 6, int rings = 40, int sectors = 160) {
  TriangleMesh m;
  const double rim = std::sqrt(2 * sphere * half_thickness - half_thickness * half_thickness);
  const double max_polar = std::asin(rim / sphere);
  // Shared rim vertices, then each cap's rings inwards and its pole.
  auto cap_point = [&](double polar, double azimuth, int side) {
    const double r = sphere * std::sin(polar);
    const double z = side * (sphere * std::cos(polar) - (sphere - half_thickness));
    return Vec3d(r * std::cos(azimuth), r * std::sin(azimuth), z);
  };
  for (int s = 0; s < sectors; ++s) m.vertices.push_back(cap_point(max_polar, 2 * M_PI * s / sectors, 1));
  for (int side : {1, -1}) {
    std::vector<std::uint32_t> previous(sectors);
    for (int s = 0; s < sectors; ++s) previous[s] = static_cast<std::uint32_t>(s);
    for (int ring = rings - 1; ring >= 1; --ring) {
      std::vector<std::uint32_t> current(sectors);
      for (int s = 0; s < sectors; ++s) {
        current[s] = static_cast<std::uint32_t>(m.vertices.size());
        m.vertices.push_back(cap_point(max_polar * ring / rings, 2 * M_PI * s / sectors, side));
      }
      for (int s = 0; s < sectors; ++s) {
        const int s1 = (s + 1) % sectors;
        if (side > 0) {
          m.triangles.push_back({previous[s], previous[s1], current[s1]});
          m.triangles.push_back({previous[s], current[s1], current[s]});
        } else {
          m.triangles.push_back({previous[s], current[s1], previous[s1]});
          m.triangles.push_back({previous[s], current[s], current[s1]});
        }
      }
      previous = current;
    }
    const auto pole = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.emplace_back(0, 0, side * half_thickness);
    for (int s = 0; s < sectors; ++s) {
      const int s1 = (s + 1) % sectors;
      if (side > 0) {
        m.triangles.push_back({previous[s], previous[s1], pole});
      } else {
        m.triangles.push_back({previous[s], pole, previous[s1]});
      }
    }
  }
  return m;
}

Cloud sampled_mesh(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed, bool normals = false) {
  sample::SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.normals = normals;
  return sample::sample_mesh(mesh, o);
}

struct Extraction {
  FeatureLines lines;
  double spacing = 0;
  std::size_t outliers = 0;
  Vec3d origin = Vec3d::Zero();
};

Extraction extract(Cloud cloud, const FeatureLineOptions& options = {}) {
  Extraction r;
  const KdTree tree = index_cloud(cloud);
  FeaturePipeline pipeline(cloud, tree);
  r.lines = pipeline.extract(CurvatureOptions{}, options);
  r.spacing = pipeline.spacing();
  r.outliers = pipeline.outliers();
  r.origin = cloud.origin;
  return r;
}

// Line samples of two runs (the second mapped back by `back`) scored against each other.
test::RidgeScore agreement(const Extraction& a, const Extraction& b, const std::function<Vec3d(const Vec3d&)>& back, double tolerance) {
  std::vector<std::vector<Vec3d>> mapped = test::polylines(b.lines, b.origin);
  for (auto& line : mapped)
    for (Vec3d& p : line) p = back(p);
  const double step = 0.25 * tolerance;
  return test::ridge_recall_precision(test::densified(mapped, step), test::densified(test::polylines(a.lines, a.origin), step),
                                      tolerance);
}

}  // namespace

TEST(GearLines, ToothEdgesAndRootsFoundAsRidgesAndValleys) {
  const TriangleMesh gear = gear_mesh();
  const std::vector<test::Crease> creases = test::mesh_creases(gear);
  ASSERT_GT(creases.size(), 100u);
  const Extraction r = extract(sampled_mesh(gear, 60000, 7));
  const double tolerance = 1.5 * r.spacing, step = 0.25 * r.spacing;
  for (int type : {static_cast<int>(FeatureType::ridge), static_cast<int>(FeatureType::valley)}) {
    const test::RidgeScore s = test::ridge_recall_precision(test::densified(test::polylines(r.lines, r.origin, type), step),
                                                            test::densified(test::crease_polylines(creases, type), step), tolerance);
    SCOPED_TRACE(::testing::Message() << (type == 0 ? "ridges" : "valleys") << " spacing " << r.spacing);
    EXPECT_GE(s.recall, 0.75) << s.recall;  // measured 0.84-0.87 (0.80-0.81 when written)
    EXPECT_GE(s.precision, 0.75) << s.precision;  // 0.90-0.99 (0.82-0.90)
  }
}

TEST(GearLines, EachCreaseIsDrawnOnce) {
  // Two parallel crest chains along one crease, both placed onto it, drew it twice. A line within
  // a spacing of a longer line of its type along 90% of its length is such a copy and goes.
  const TriangleMesh gear = gear_mesh();
  const Cloud cloud = sampled_mesh(gear, 60000, 7);
  FeatureLineOptions kept_all;
  kept_all.duplicate_spacings = 0;
  const Extraction once = extract(cloud), twice = extract(cloud, kept_all);
  const double step = 0.25 * once.spacing;
  // Lines that are copies, by brute force: the share of a line's samples within a spacing of the
  // longer lines of its type.
  const auto copies = [&](const Extraction& e) {
    std::size_t n = 0;
    for (int type : {static_cast<int>(FeatureType::ridge), static_cast<int>(FeatureType::valley)}) {
      const auto lines = test::densified(test::polylines(e.lines, e.origin, type), step);
      for (std::size_t i = 0; i < lines.size(); ++i) {
        std::vector<std::vector<Vec3d>> longer;
        for (std::size_t j = 0; j < lines.size(); ++j)
          if (j != i && lines[j].size() > lines[i].size()) longer.push_back(lines[j]);
        if (!longer.empty() && test::ridge_recall_precision({lines[i]}, longer, once.spacing).precision >= 0.95) ++n;
      }
    }
    return n;
  };
  const auto recall = [&](const Extraction& e) {
    return test::ridge_recall_precision(test::densified(test::polylines(e.lines, e.origin), step),
                                        test::densified(test::crease_polylines(test::mesh_creases(gear)), step),
                                        1.5 * once.spacing).recall;
  };
  const std::size_t before = copies(twice), after = copies(once);
  SCOPED_TRACE(::testing::Message() << twice.lines.lines.size() << " lines, " << before << " copies; with the rule "
                                    << once.lines.lines.size() << " lines, " << after << " copies; recall "
                                    << recall(twice) << " -> " << recall(once));
  // Measured (seed 7): 164 lines with 31 copies; with the rule 130 lines, none a copy, and the
  // creases' recall within 1.5 spacings 0.865 both.
  ASSERT_GT(before, 5u);  // the copies are there to be removed
  EXPECT_EQ(after, 0u);
  EXPECT_EQ(once.lines.report.duplicate_lines, twice.lines.lines.size() - once.lines.lines.size());
  EXPECT_EQ(twice.lines.report.duplicate_lines, 0u);
  EXPECT_GE(recall(once), recall(twice) - 0.01);
}

TEST(GearLines, FoundThroughNoiseUpToTwiceTheSpacing) {
  // A dense scan of a noisy scanner: every point off the surface by a normal random offset of
  // one or two spacings along each axis. Over the 30 neighbours of the estimates that is a
  // blob; the noise is measured and taken out first (estimate/denoise.h). Without that:
  // ridge recall 0.60 and precision 0.63 at one spacing, 0.42 and 0.59 at two.
  const TriangleMesh gear = gear_mesh();
  const std::vector<test::Crease> creases = test::mesh_creases(gear);
  const Cloud clean = sampled_mesh(gear, 60000, 7);
  double spacing = 0;
  {
    const KdTree tree(clean);
    spacing = median_spacing(tree);
  }
  for (double ratio : {1.0, 2.0}) {
    Cloud noisy = clean;
    std::mt19937_64 random(21);
    std::normal_distribution<float> normal(0, static_cast<float>(ratio * spacing));
    for (Vec3f& p : noisy.points) p += Vec3f(normal(random), normal(random), normal(random));
    const KdTree tree = index_cloud(noisy);
    FeaturePipeline pipeline(noisy, tree);
    SCOPED_TRACE(ratio);
    EXPECT_TRUE(pipeline.denoised());
    EXPECT_NEAR(pipeline.noise().sigma, ratio * spacing, 0.15 * ratio * spacing);
    const FeatureLines lines = pipeline.extract(CurvatureOptions{}, FeatureLineOptions{});
    const double tolerance = 1.5 * ratio * spacing, step = 0.25 * spacing;
    for (int type : {static_cast<int>(FeatureType::ridge), static_cast<int>(FeatureType::valley)}) {
      const test::RidgeScore s = test::ridge_recall_precision(
          test::densified(test::polylines(lines, noisy.origin, type), step),
          test::densified(test::crease_polylines(creases, type), step), tolerance);
      SCOPED_TRACE(type == 0 ? "ridges" : "valleys");
      EXPECT_GE(s.recall, 0.65) << s.recall;  // measured 0.76-0.82 (0.75-0.78 when written)
      EXPECT_GE(s.precision, 0.65) << s.precision;  // 0.81-0.98 (0.78-0.96)
    }
  }
}

TEST(GearLines, UnderNoiseTheSurroundingsAreMeasuredInNoiseWidths) {
  // With noise of two spacings the estimates see a crease over a band that grows with the noise,
  // not with the spacing; surroundings 6-12 spacings away still lie in it, and a tooth's tip,
  // rounded by the noise, stands out of nothing. The ring is in units of max(spacing, noise).
  const TriangleMesh gear = gear_mesh();
  const std::vector<test::Crease> creases = test::mesh_creases(gear);
  Cloud noisy = sampled_mesh(gear, 60000, 7);
  double spacing = 0;
  {
    const KdTree tree(noisy);
    spacing = median_spacing(tree);
  }
  std::mt19937_64 random(21);
  std::normal_distribution<float> normal(0, static_cast<float>(2 * spacing));
  for (Vec3f& p : noisy.points) p += Vec3f(normal(random), normal(random), normal(random));
  const KdTree tree = index_cloud(noisy);
  FeaturePipeline pipeline(noisy, tree);
  ASSERT_TRUE(pipeline.denoised());
  const double scale = pipeline.noise().sigma / pipeline.spacing();
  ASSERT_GT(scale, 1.5);
  FeatureLineOptions in_spacings;  // the ring 6-12 spacings, as before
  in_spacings.ring.inner_spacings /= scale;
  in_spacings.ring.outer_spacings /= scale;
  const FeatureLines by_noise = pipeline.extract(CurvatureOptions{}, FeatureLineOptions{});
  const FeatureLines by_spacing = pipeline.extract(CurvatureOptions{}, in_spacings);
  const double tolerance = 3 * spacing, step = 0.25 * spacing;
  const auto truth = test::densified(test::crease_polylines(creases), step);
  const auto score = [&](const FeatureLines& lines) {
    return test::ridge_recall_precision(test::densified(test::polylines(lines, noisy.origin), step), truth, tolerance);
  };
  const test::RidgeScore a = score(by_noise), b = score(by_spacing);
  SCOPED_TRACE(::testing::Message() << "noise ring: recall " << a.recall << " precision " << a.precision
                                    << "; spacing ring: recall " << b.recall << " precision " << b.precision);
  // Measured: recall 0.76 -> 0.81, precision 0.91 both (all creases, within 3 spacings; 0.77 -> 0.80
  // and 0.91 -> 0.90 when written).
  EXPECT_GE(a.recall, b.recall + 0.02);
  EXPECT_GE(a.precision, b.precision - 0.03);
  EXPECT_GE(a.recall, 0.75);
}

TEST(GearLines, LinesLieOnTheCreaseBetweenTheSamples) {
  const TriangleMesh gear = gear_mesh();
  const Extraction r = extract(sampled_mesh(gear, 60000, 8));
  const sample::PolylineDistance to_creases(test::crease_polylines(test::mesh_creases(gear)), 2 * r.spacing);
  // Away from the corners (within 3 spacings of another crease the plane fits see three faces).
  std::vector<double> distance;
  for (const auto& line : test::densified(test::polylines(r.lines, r.origin), 0.25 * r.spacing))
    for (const Vec3d& p : line) {
      const double d = to_creases.distance(p, 2 * r.spacing);
      if (std::isfinite(d)) distance.push_back(d);
    }
  ASSERT_GT(distance.size(), 1000u);
  std::sort(distance.begin(), distance.end());
  // Measured 0.27 spacings on the gear, whose tooth tips are 16 spacings wide; 0.04 on a
  // box's long edges.
  EXPECT_LT(distance[distance.size() / 2], 0.35 * r.spacing);
}

TEST(GearLines, BothEdgesOfANarrowTipLandAreFound) {
  // Tips 7 spacings wide: the estimates see both of a tip's edges from its middle and read the
  // tip as one rounded crease, strongest in the middle, 3 spacings from either edge. The profile
  // across that line is a flat between two kinks, so its two edges are drawn instead.
  const TriangleMesh gear = gear_mesh(16, 20, 3, 5, 0.10);
  const std::vector<test::Crease> creases = test::mesh_creases(gear);
  const Cloud cloud = sampled_mesh(gear, 60000, 9);
  FeatureLineOptions merged;
  merged.split_lands = false;
  const Extraction split = extract(cloud), one = extract(cloud, merged);
  const double step = 0.25 * split.spacing, tolerance = 1.5 * split.spacing;
  const auto truth = test::densified(test::crease_polylines(creases, static_cast<int>(FeatureType::ridge)), step);
  const auto score = [&](const Extraction& r) {
    return test::ridge_recall_precision(test::densified(test::polylines(r.lines, r.origin, 0), step), truth, tolerance);
  };
  const test::RidgeScore with = score(split), without = score(one);
  SCOPED_TRACE(::testing::Message() << "spacing " << split.spacing << " without the split: recall " << without.recall
                                    << " precision " << without.precision << "; with it: recall " << with.recall
                                    << " precision " << with.precision << ", " << split.lines.report.land_splits
                                    << " splits");
  // Measured with seed 9: 5 of the 16 tips split; ridge recall 0.57 -> 0.59, precision 0.70 ->
  // 0.71 (seeds 5-10: recall +0.013 to +0.038, precision within 0.002 or up). Before the side
  // planes kept to the point's own sheet, the end trimming read most lines near a tip's edges as
  // beside them and took them before the split saw them: recall 0.51 -> 0.56, precision 0.73 ->
  // 0.77 with seed 9, +0.012 to +0.025 recall with the other seeds.
  EXPECT_GE(split.lines.report.land_splits, 3u);
  EXPECT_EQ(one.lines.report.land_splits, 0u);
  EXPECT_GE(with.recall, without.recall + 0.01) << with.recall;
  EXPECT_GE(with.precision, without.precision) << with.precision;
}

TEST(WallLines, BothSquareEdgesOfAThinWallsEndAreFound) {
  // A wall 5 spacings thick: its end is a flat as narrow as a gear's tip land, but between two
  // square edges, so the profile across the line on it has vertical flanks, which a height
  // profile over the point's plane cannot follow; fitted by orthogonal distances it is a pair of
  // corners. Bar along z, cross-section 30 x 0.44 (the spacing is about 0.085).
  const TriangleMesh wall = bar_mesh({{15, -0.22}, {15, 0.22}, {-15, 0.22}, {-15, -0.22}}, 15);
  const std::vector<test::Crease> creases = test::mesh_creases(wall);
  const Cloud cloud = sampled_mesh(wall, 60000, 9);
  FeatureLineOptions merged;
  merged.split_lands = false;
  const Extraction split = extract(cloud), one = extract(cloud, merged);
  const double step = 0.25 * split.spacing, tolerance = split.spacing;
  // The four edges along z at the wall's two ends.
  std::vector<test::Crease> ends;
  for (const test::Crease& c : creases)
    if (std::abs(c.a.z() - c.b.z()) > 20) ends.push_back(c);
  ASSERT_EQ(ends.size(), 4u);
  const auto truth = test::densified(test::crease_polylines(ends, static_cast<int>(FeatureType::ridge)), step);
  const auto recall = [&](const Extraction& r) {
    return test::ridge_recall_precision(test::densified(test::polylines(r.lines, r.origin, 0), step), truth, tolerance).recall;
  };
  const double with = recall(split), without = recall(one);
  SCOPED_TRACE(::testing::Message() << "spacing " << split.spacing << ", wall " << 0.44 / split.spacing
                                    << " spacings; recall of the end edges without the split " << without << ", with it "
                                    << with << ", " << split.lines.report.land_splits << " splits");
  // Measured with seed 9: recall 0.14 without the split (one line along the middle of each end,
  // 2.7 spacings from both edges), 0.75 with it (15 lines split).
  EXPECT_GE(split.lines.report.land_splits, 1u);
  EXPECT_GE(with, 0.6);
  EXPECT_GE(with, without + 0.4);
}

TEST(GearLines, LandSplitOptionsOutOfRangeAreRefusedByName) {
  const auto message = [](const LandSplitOptions& o) {
    try {
      validate(o, "features");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LandSplitOptions o;
  EXPECT_EQ(message(o), "");
  o.min_fraction = 0;
  EXPECT_NE(message(o).find("features: min_fraction=0"), std::string::npos) << message(o);
  o = {};
  o.half_width_spacings = 1;  // narrower than twice the least offset
  EXPECT_NE(message(o).find("half_width_spacings"), std::string::npos) << message(o);
  o = {};
  o.max_misfit_ratio = NAN;
  EXPECT_NE(message(o).find("max_misfit_ratio"), std::string::npos) << message(o);
}

TEST(CylinderLines, ARoundedEdgeIsNotSplitAsALand) {
  // A fillet reads as a band of curvature like a narrow land, but it turns evenly: no flat
  // between two kinks fits it better than one kink.
  // A bar along z whose cross-section is a square with one corner rounded (radius 1.2, about 10
  // spacings round, as wide as a narrow land; 24 facets of 3.75 degrees: no facet edge is a crease).
  std::vector<Eigen::Vector2d> profile{{-10, -10}, {10, -10}};
  for (int k = 0; k <= 24; ++k) {
    const double a = 0.5 * M_PI * k / 24;
    profile.emplace_back(8.8 + 1.2 * std::cos(a), 8.8 + 1.2 * std::sin(a));
  }
  profile.emplace_back(-10, 10);
  const TriangleMesh m = bar_mesh(profile, 20);
  const Extraction r = extract(sampled_mesh(m, 60000, 5));
  // The fillet has lines of its own (the curvature steps where it meets the flat sides read as
  // creases to the 30 neighbours), but none is split as a land.
  std::size_t along_fillet = 0;
  for (const auto& line : test::polylines(r.lines, r.origin)) {
    std::size_t on = 0;
    for (const Vec3d& p : line) on += std::hypot(p.x() - 8.8, p.y() - 8.8) < 3 && std::abs(p.z()) < 15;
    along_fillet += on > line.size() / 2;
  }
  ASSERT_GT(along_fillet, 0u);
  EXPECT_EQ(r.lines.report.land_splits, 0u);
}

TEST(CylinderLines, ACylinderAloneGivesNoLines) {
  sample::SampleOptions o;
  o.points = 30000;
  o.seed = 9;
  const Extraction r = extract(sample::sample_cylinder(5, 30, o));
  // Its open ends are boundaries, not creases: nothing farther than 3 spacings from them.
  for (const auto& line : test::polylines(r.lines, r.origin))
    for (const Vec3d& p : line) EXPECT_GT(std::abs(p.z()), 15 - 3 * r.spacing) << p.transpose();
}

namespace {

// A regular prism of `sides` flat sides round the z axis (radius `radius` to the corners),
// z in [-half_height, half_height], caps fanned from the axis.
TriangleMesh prism_mesh(int sides, double radius = 20, double half_height = 15) {
  std::vector<Eigen::Vector2d> profile;
  for (int k = 0; k < sides; ++k) profile.emplace_back(radius * std::cos(2 * M_PI * k / sides), radius * std::sin(2 * M_PI * k / sides));
  return bar_mesh(profile, half_height);
}

// Distance from (x, y) to the closed polygon `profile`.
double distance_to_profile(const std::vector<Eigen::Vector2d>& profile, const Eigen::Vector2d& q) {
  double best = INFINITY;
  for (std::size_t k = 0; k < profile.size(); ++k) {
    const Eigen::Vector2d a = profile[k], b = profile[(k + 1) % profile.size()];
    const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (q - (a + t * (b - a))).norm());
  }
  return best;
}

}  // namespace

TEST(CylinderLines, AFacetedCylinderGivesOnlyItsRims) {
  // A cylinder exported as 24 flat facets, 15 degrees apart: every facet edge is a crease to the
  // estimates, and without the facet rule each one is drawn (parallel stripes round the side).
  const Cloud cloud = sampled_mesh(prism_mesh(24), 60000, 11);
  FeatureLineOptions off;
  off.facet_stripes.max_turn_deg = 0;
  const auto side_points = [](const Extraction& r) {
    std::size_t n = 0;
    for (const auto& line : test::polylines(r.lines, r.origin))
      for (const Vec3d& p : line) n += std::abs(p.z()) < 15 - 3 * r.spacing;
    return n;
  };
  const Extraction stripes = extract(cloud, off);
  const std::size_t before = side_points(stripes);
  ASSERT_GT(before, 1000u);  // the stripes are there to be removed (measured 1600)
  const Extraction r = extract(cloud);
  EXPECT_LT(side_points(r), before / 10) << before;  // a few short stubs where a stripe meets a rim
  EXPECT_GT(r.lines.report.facet_stripes, 12u);
  // The rims (90 degrees) stay: each within 1.5 spacings of a line along 90% of its length.
  const std::vector<test::Crease> rims = test::mesh_creases(prism_mesh(24), 30);
  const double step = 0.25 * r.spacing;
  const test::RidgeScore s = test::ridge_recall_precision(test::densified(test::polylines(r.lines, r.origin), step),
                                                          test::densified(test::crease_polylines(rims, -1), step),
                                                          1.5 * r.spacing);
  EXPECT_GE(s.recall, 0.9) << s.recall;
}

TEST(CylinderLines, FacetEdgesShallowerThanACreaseGiveNoLines) {
  // 48 facets, 7.5 degrees apart: less than the 10 degrees at which the side planes see a crease,
  // and too few facet edges are drawn for the facet rule's parallel neighbours. A free end on no
  // fold is off the crease, so such lines are cut back, and short ones go.
  const TriangleMesh prism = prism_mesh(48);
  const Cloud cloud = sampled_mesh(prism, 60000, 11);
  const auto side_length = [](const Extraction& r) {  // line length on the side, in spacings
    double length = 0;
    for (const auto& line : test::polylines(r.lines, r.origin))
      for (std::size_t k = 1; k < line.size(); ++k)
        if (std::abs(0.5 * (line[k] + line[k - 1]).z()) < 15 - 3 * r.spacing) length += (line[k] - line[k - 1]).norm();
    return length / r.spacing;
  };
  FeatureLineOptions untrimmed;
  untrimmed.trim_off_crease = false;
  const double before = side_length(extract(cloud, untrimmed));
  ASSERT_GT(before, 20.0);  // the lines are there to be removed (measured 108)
  const Extraction r = extract(cloud);
  EXPECT_LT(side_length(r), 5.0) << before;  // measured 0; 39 before this rule, on a cloud like it
  // The rims (90 degrees) stay.
  const double step = 0.25 * r.spacing;
  const test::RidgeScore s = test::ridge_recall_precision(
      test::densified(test::polylines(r.lines, r.origin), step),
      test::densified(test::crease_polylines(test::mesh_creases(prism, 30), -1), step), 1.5 * r.spacing);
  EXPECT_GE(s.recall, 0.95) << s.recall;
}

TEST(CylinderLines, AHexagonalPrismKeepsItsSideEdges) {
  // Six sides: 60 degrees per edge is a crease, not a facet of something round.
  const TriangleMesh prism = prism_mesh(6);
  const Extraction r = extract(sampled_mesh(prism, 60000, 12));
  EXPECT_EQ(r.lines.report.facet_stripes, 0u);
  const double step = 0.25 * r.spacing;
  const test::RidgeScore s =
      test::ridge_recall_precision(test::densified(test::polylines(r.lines, r.origin), step),
                                   test::densified(test::crease_polylines(test::mesh_creases(prism), -1), step), 1.5 * r.spacing);
  EXPECT_GE(s.recall, 0.9) << s.recall;
  EXPECT_GE(s.precision, 0.9) << s.precision;
}

TEST(ChamferLines, ALineAlongANarrowChamferStaysOnTheSurface) {
  // A square bar whose four long edges are cut by 45-degree chamfers 3 spacings wide. Beyond the
  // side windows' gap (1.5 spacings) the planes fitted on either side of a chamfer are the two
  // faces, which meet at the corner the chamfer cut away, a spacing and a half outside the bar.
  // Placement must not move the line out there, off the surface.
  const double half = 10, leg = 0.26;  // the chamfer is leg x sqrt(2) wide
  const double h = half - leg;
  const std::vector<Eigen::Vector2d> profile{{half, -h}, {half, h}, {h, half}, {-h, half},
                                             {-half, h}, {-half, -h}, {-h, -half}, {h, -half}};
  const TriangleMesh bar = bar_mesh(profile, 20);
  const Cloud cloud = sampled_mesh(bar, 60000, 13);
  FeatureLineOptions unchecked;
  unchecked.max_off_surface = 0;
  const Extraction r = extract(cloud), off = extract(cloud, unchecked);
  const double width = leg * std::sqrt(2.0) / r.spacing;
  ASSERT_GT(width, 2.5);
  ASSERT_LT(width, 3.5);
  // Mean distance (spacings) from the surface of the line points along the chamfers, away from
  // the caps; and the points counted.
  const auto off_surface = [&](const Extraction& e, std::size_t* count) {
    double sum = 0;
    *count = 0;
    for (const auto& line : test::polylines(e.lines, e.origin))
      for (const Vec3d& p : line) {
        if (std::abs(p.z()) > 15 || std::hypot(p.x(), p.y()) < half * std::sqrt(2.0) - 1) continue;  // along a chamfer
        sum += distance_to_profile(profile, p.head<2>()) / e.spacing;
        ++*count;
      }
    return *count ? sum / static_cast<double>(*count) : INFINITY;
  };
  std::size_t n = 0, n_off = 0;
  const double d = off_surface(r, &n), d_off = off_surface(off, &n_off);
  SCOPED_TRACE(::testing::Message() << "chamfer " << width << " spacings wide; lines " << d << " spacings off the surface ("
                                    << n << " points), " << d_off << " without the test (" << n_off << ")");
  ASSERT_GT(n, 100u);  // the chamfers have lines
  EXPECT_LT(d, 0.5);
  EXPECT_GT(d_off, 2 * d);
  // And the chamfers' creases have their lines: each within 2 spacings of a line, away from the
  // caps (one line along a chamfer's middle, 1.5 from either crease). Measured 0.85 of their
  // length, 0.12 without the test.
  std::vector<test::Crease> creases;
  for (const test::Crease& c : test::mesh_creases(bar, 30))
    if (std::abs(c.a.z() - c.b.z()) > 1) creases.push_back(c);
  std::vector<std::vector<Vec3d>> middles;
  for (const test::Crease& c : creases) middles.push_back({c.a + 0.25 * (c.b - c.a), c.a + 0.75 * (c.b - c.a)});
  const double step = 0.25 * r.spacing;
  const auto recall = [&](const Extraction& e) {
    return test::ridge_recall_precision(test::densified(test::polylines(e.lines, e.origin), step),
                                        test::densified(middles, step), 2 * r.spacing).recall;
  };
  EXPECT_GE(recall(r), 0.8) << recall(r) << " (without the test " << recall(off) << ")";
}

TEST(ThinShapes, LensNormalsPointOutOnBothFaces) {
  const Cloud lens = sampled_mesh(lens_mesh(), 60000, 10, /*normals=*/true);
  Cloud c = lens;
  const KdTree tree = index_cloud(c);
  FeaturePipeline pipeline(c, tree);
  const CurvatureField& f = pipeline.field(CurvatureOptions{});
  for (int side : {1, -1}) {
    std::size_t total = 0, outward = 0;
    for (std::size_t k = 0; k < f.size(); ++k) {
      const std::size_t i = pipeline.kept_to_cloud()[k];
      if (side * c.points[i].z() < 1) continue;  // a face, not the rim
      ++total;
      outward += f.normals[k].dot(c.normals[i]) > 0;
    }
    SCOPED_TRACE(side > 0 ? "top" : "bottom");
    ASSERT_GT(total, 10000u);
    EXPECT_GE(static_cast<double>(outward), 0.99 * static_cast<double>(total));
  }
}

TEST(ThinShapes, SheetEightSpacingsThickHasOutwardNormals) {
  // Thinner than about 5 spacings, the 30 neighbours of a point span both faces and its normal
  // is lost before any orientation (docs/features.md).
  sample::SampleOptions o;
  o.points = 40000;
  o.seed = 11;
  o.normals = true;
  Cloud sheet = sample::sample_box(Vec3d(40, 30, 1.0), o);
  const KdTree tree = index_cloud(sheet);
  FeaturePipeline pipeline(sheet, tree);
  ASSERT_LT(1.0 / pipeline.spacing(), 10.0);  // the sheet is a few spacings thick
  const CurvatureField& f = pipeline.field(CurvatureOptions{});
  std::size_t outward = 0;
  for (std::size_t k = 0; k < f.size(); ++k) outward += f.normals[k].dot(sheet.normals[pipeline.kept_to_cloud()[k]]) > 0;
  EXPECT_GE(static_cast<double>(outward), 0.99 * static_cast<double>(f.size()));
}

TEST(Pose, LinesOfARotatedCloudAreTheRotatedLines) {
  // The lines are grown in an order that does not follow the pose (features.md, "canonical
  // order"), so a rotated cloud differs from the original only by the rounding of its float
  // coordinates: the same lines within half a spacing (measured 1.00 in all three poses).
  const TriangleMesh gear = gear_mesh();
  const Cloud base = sampled_mesh(gear, 40000, 12);
  const Extraction original = extract(base);
  ASSERT_GT(original.lines.lines.size(), 20u);
  std::mt19937_64 random(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)).normalized();
    const Eigen::Matrix3d rot = q.toRotationMatrix();
    const Vec3d shift(normal(random) * 30, normal(random) * 30, normal(random) * 30);
    Cloud moved = base;
    for (Vec3f& p : moved.points) p = (rot * (base.origin + p.cast<double>()) + shift).cast<float>();
    const Extraction rotated = extract(moved);
    const test::RidgeScore s = agreement(original, rotated, [&](const Vec3d& p) { return Vec3d(rot.transpose() * (p - shift)); },
                                        0.5 * original.spacing);
    SCOPED_TRACE(trial);
    EXPECT_GE(test::f1(s), 0.95) << s.precision << " " << s.recall;
  }
}

TEST(Pose, LinesOfARotatedNoisyCloudAreTheRotatedLines) {
  // Under noise the denoising, the noise-width ring and the crest choices are near ties
  // everywhere, so the rounding of a rotated cloud's coordinates tips a few; nothing may follow
  // the pose itself (a ring median over every k-th point by canonical index did: near-equal
  // distances from the centroid swap ranks, and the pinion with 0.25% noise agreed with its
  // rotation to F1 0.88 within half a spacing, this gear 0.93-0.94). Measured 1.00.
  const TriangleMesh gear = gear_mesh();
  Cloud base = sampled_mesh(gear, 40000, 12);
  double spacing = 0;
  {
    const KdTree tree(base);
    spacing = median_spacing(tree);
  }
  std::mt19937_64 random(5);
  std::normal_distribution<float> noise(0, static_cast<float>(2 * spacing));
  for (Vec3f& p : base.points) p += Vec3f(noise(random), noise(random), noise(random));
  const Extraction original = extract(base);
  ASSERT_GT(original.lines.lines.size(), 20u);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)).normalized();
    const Eigen::Matrix3d rot = q.toRotationMatrix();
    Cloud moved = base;
    for (Vec3f& p : moved.points) p = (rot * (base.origin + p.cast<double>())).cast<float>();
    const Extraction rotated = extract(moved);
    const test::RidgeScore s = agreement(original, rotated, [&](const Vec3d& p) { return Vec3d(rot.transpose() * p); },
                                        0.5 * original.spacing);
    SCOPED_TRACE(trial);
    EXPECT_GE(test::f1(s), 0.95) << s.precision << " " << s.recall;
  }
}

TEST(Pose, LinesOfAScaledCloudAreTheScaledLines) {
  // Inches to millimetres, millimetres to metres: nothing measured from the cloud is rounded in
  // its own unit (only ratios of its lengths are), so the lines scale with it (1.00).
  const TriangleMesh gear = gear_mesh();
  const Cloud base = sampled_mesh(gear, 40000, 12);
  const Extraction original = extract(base);
  for (double factor : {25.4, 0.001}) {
    Cloud scaled = base;
    for (Vec3f& p : scaled.points) p = ((base.origin + p.cast<double>()) * factor).cast<float>();
    scaled.origin = Vec3d::Zero();
    const Extraction r = extract(scaled);
    SCOPED_TRACE(factor);
    EXPECT_NEAR(r.spacing / original.spacing, factor, 1e-4 * factor);
    const test::RidgeScore s = agreement(original, r, [&](const Vec3d& p) { return Vec3d(p / factor); }, 0.5 * original.spacing);
    EXPECT_GE(test::f1(s), 0.95) << s.precision << " " << s.recall;
  }
}

TEST(Pose, PointsReadInAnotherOrderGiveTheSameLines) {
  const TriangleMesh gear = gear_mesh();
  const Cloud base = sampled_mesh(gear, 40000, 12);
  Cloud shuffled = base;
  std::vector<std::size_t> order(base.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(8));
  for (std::size_t k = 0; k < order.size(); ++k) shuffled.points[k] = base.points[order[k]];
  shuffled.fields.clear();
  Cloud plain = base;
  plain.fields.clear();
  const Extraction a = extract(plain), b = extract(shuffled);
  auto identity = [](const Vec3d& p) { return p; };
  EXPECT_GE(test::f1(agreement(a, b, identity, 0.1 * a.spacing)), 0.999);
}

TEST(StrayPoints, OneFarPointOrAFewChangeNoLine) {
  const TriangleMesh gear = gear_mesh();
  Cloud base = sampled_mesh(gear, 40000, 13);
  base.fields.clear();  // points only, so that points can be added
  const Extraction clean = extract(base);
  auto identity = [](const Vec3d& p) { return p; };
  // One point 10, 10^4 or 10^7 times the part's size away: left out, the same lines, and no
  // length derived from the cloud (spacing, slices, radii) moves, so time and memory stay put.
  for (double far : {10.0, 1e4, 1e7}) {
    Cloud with = base;
    with.points.push_back(Vec3f(static_cast<float>(46 * far), 0, 0));
    const Extraction r = extract(with);
    SCOPED_TRACE(far);
    EXPECT_EQ(r.outliers, 1u);
    EXPECT_DOUBLE_EQ(r.spacing, clean.spacing);
    EXPECT_GE(test::f1(agreement(clean, r, identity, 0.5 * clean.spacing)), 0.98);
  }
  // 0.1% of the points scattered through the part's box and around it: most are left out; the
  // few that land within a spacing or two of the surface stay and nudge the estimates there. They
  // also move the median spacing by about 2e-4, which the spacing's steps of 1/64 octave absorb
  // (unrounded, every radius moved and the lines agreed to 0.97 within half a spacing).
  Cloud with = base;
  std::mt19937_64 random(6);
  std::uniform_real_distribution<float> u(-30, 30);
  for (std::size_t k = 0; k < base.size() / 1000; ++k) with.points.push_back(Vec3f(u(random), u(random), u(random) / 3));
  const Extraction r = extract(with);
  EXPECT_GE(r.outliers, base.size() / 2000);
  EXPECT_DOUBLE_EQ(r.spacing, clean.spacing);
  EXPECT_GE(test::f1(agreement(clean, r, identity, 0.5 * clean.spacing)), 0.98) << r.outliers << " left out";  // 0.997
}

TEST(StrayPoints, OnePassGivesTheFlagsAndTheMedianSpacingOfAllPoints) {
  // find_stray_points takes the spacing from the test's own neighbours: the same flags as
  // find_outliers, and the median nearest distinct distance over every point, brute force.
  const TriangleMesh gear = gear_mesh();
  Cloud c = sampled_mesh(gear, 3000, 14);
  c.fields.clear();
  c.points.push_back(c.points[5]);  // a copy: its nearest distinct point is another one
  c.points.push_back(Vec3f(0, 0, 40));  // hovering far off the gear
  const KdTree tree(c);
  const StrayPoints s = find_stray_points(tree);
  std::vector<double> nearest;
  for (std::size_t i = 0; i < c.size(); ++i) {
    double best = INFINITY;
    for (std::size_t j = 0; j < c.size(); ++j) {
      const double d = (c.points[i] - c.points[j]).cast<double>().norm();
      if (d > 0) best = std::min(best, d);
    }
    nearest.push_back(best);
  }
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2), nearest.end());
  EXPECT_NEAR(s.spacing, nearest[nearest.size() / 2], 1e-6 * s.spacing);
  EXPECT_EQ(s.outlier, find_outliers(tree, s.spacing));
  EXPECT_EQ(s.outlier.back(), 1);
}

TEST(StrayPoints, FromTheEstimatesNeighbourTableTheSameFlagsAndSpacing) {
  // The pipeline finds the estimates' 30 neighbours once and takes the stray test's 10 from them.
  const TriangleMesh gear = gear_mesh();
  Cloud c = sampled_mesh(gear, 5000, 15);
  c.fields.clear();
  c.points.push_back(c.points[7]);       // a copy
  c.points.push_back(Vec3f(0, 0, 40));   // hovering
  c.points.push_back(Vec3f(500, 0, 0));  // far
  const KdTree tree(c);
  const NeighbourIndices table = find_neighbours(tree, 30);
  const StrayPoints queried = find_stray_points(tree), shared = find_stray_points(tree, table);
  EXPECT_EQ(shared.outlier, queried.outlier);
  EXPECT_EQ(shared.spacing, queried.spacing);
  EXPECT_EQ(std::count(shared.outlier.begin(), shared.outlier.end(), 1), 2);
  const NeighbourIndices narrow = find_neighbours(tree, 5);
  EXPECT_THROW(find_stray_points(tree, narrow), Error);  // fewer than the test's 10
}

TEST(StrayPoints, TheKeptPointsRowsComeFromTheWholeCloudsTable) {
  // neighbours_of_kept: every row equals the kept points' own query (the points are random, so
  // no two neighbours tie), whether or not a left-out point was among its neighbours.
  const TriangleMesh gear = gear_mesh();
  Cloud all = sampled_mesh(gear, 4000, 16);
  all.fields.clear();
  const KdTree all_tree(all);
  std::vector<std::uint32_t> kept;
  Cloud some;
  for (std::uint32_t i = 0; i < all.size(); ++i)
    if (i % 7 != 3) {
      kept.push_back(i);
      some.points.push_back(all.points[i]);
    }
  const KdTree some_tree(some);
  const NeighbourIndices table = find_neighbours(all_tree, 12);
  const NeighbourIndices from_all = neighbours_of_kept(table, some_tree, kept), own = find_neighbours(some_tree, 12);
  ASSERT_EQ(from_all.k, own.k);
  EXPECT_EQ(from_all.indices, own.indices);
  std::vector<std::uint32_t> bad = kept;
  bad.back() = static_cast<std::uint32_t>(all.size());
  EXPECT_THROW(neighbours_of_kept(table, some_tree, bad), Error);
}
