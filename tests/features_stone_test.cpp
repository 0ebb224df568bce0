// Feature lines end to end on sampled shapes with known ridges (method.md B): the knapped stone tool
// (ground-truth scar boundaries from its construction), a noisy stone tool, a box (12 edges) and
// a plane (nothing). The whole pipeline (FeaturePipeline: stray points, spacing, estimates,
// lines), all with its defaults.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_pipeline.h>
#include "support/analytic.h"
#include <cloudcurves/sample/biface.h>
#include <cloudcurves/sample/stone_tool.h>
#include <gtest/gtest.h>

#include <cmath>

#include "support/ridge_score.h"

using namespace cloudcurves;

namespace {

struct Extracted {
  Cloud cloud;
  FeatureLines lines;
  double spacing = 0;
};

Extracted extract(Cloud cloud, const FeatureLineOptions& options = {}) {
  Extracted e;
  {
    const KdTree tree = index_cloud(cloud);
    FeaturePipeline pipeline(cloud, tree);
    e.spacing = pipeline.spacing();
    e.lines = pipeline.extract(CurvatureOptions{}, options);
  }
  e.cloud = std::move(cloud);
  return e;
}

using Score = test::RidgeScore;

// The extracted ridge lines (the smoothed polylines, world coordinates) against `truth`: recall
// and precision as tests/support/ridge_score.h defines them.
Score score(const Extracted& e, const std::vector<std::vector<Vec3d>>& truth, double tolerance) {
  std::vector<std::vector<Vec3d>> ridges;
  for (const auto& l : e.lines.lines) {
    if (l.type != FeatureType::ridge) continue;
    ridges.emplace_back();
    for (const Vec3d& p : l.polyline) ridges.back().push_back(p + e.cloud.origin);
  }
  return test::ridge_recall_precision(ridges, truth, tolerance);
}

}  // namespace

TEST(StoneToolLines, RidgesFoundAtTheScarBoundaries) {
  const sample::StoneTool tool = sample::make_stone_tool(1);
  sample::SampleOptions o;
  o.points = 100000;
  const Extracted e = extract(sample::sample_stone_tool(tool, o));
  const Score s = score(e, sample::ridge_curves(tool, 0.5), 1.0);
  SCOPED_TRACE(::testing::Message() << "seed 1, 100k points, spacing " << e.spacing << ", sigma " << e.lines.report.sigma);
  EXPECT_GE(s.recall, 0.90) << s.recall;
  EXPECT_GE(s.precision, 0.95) << s.precision;
}

TEST(StoneToolLines, SharpLinesAreTheCuttingEdge) {
  // Sharp lines are drawn thick. The cutting edge, where the two faces' scars meet, folds by
  // 90-120 degrees on both tools; the aretes between scars of one face by 10-60 (stone_ridges'
  // dihedral_deg). So the sharp lines must be the cutting edge, and the aretes thin.
  for (int family = 0; family < 2; ++family) {
    const sample::StoneTool tool = family == 0 ? sample::make_stone_tool(1) : sample::make_biface(1);
    sample::SampleOptions o;
    o.points = family == 0 ? 100000 : 150000;
    const Extracted e = extract(sample::sample_stone_tool(tool, o));
    std::vector<std::vector<Vec3d>> outline, aretes, sharp, thin;
    for (sample::StoneRidge& r : sample::stone_ridges(tool, 0.5)) (r.outline ? outline : aretes).push_back(std::move(r.points));
    for (const auto& l : e.lines.lines) {
      if (l.type != FeatureType::ridge) continue;
      auto& to = l.sharp ? sharp : thin;
      to.emplace_back();
      for (const Vec3d& p : l.polyline) to.back().push_back(p + e.cloud.origin);
    }
    SCOPED_TRACE(family == 0 ? "handaxe" : "biface");
    const Score edge = test::ridge_recall_precision(sharp, outline, 1.0);
    EXPECT_GE(edge.recall, 0.8);     // the cutting edge is drawn sharp (1.00 / 1.00)
    EXPECT_GE(edge.precision, 0.8);  // and sharp lines are on it (0.85 / 0.94)
    // Of the line length along the aretes (within 1 mm of one, 2 mm clear of the outline),
    // little is sharp.
    const sample::PolylineDistance to_aretes(aretes, 1.0), to_outline(outline, 2.0);
    auto along_aretes = [&](const std::vector<std::vector<Vec3d>>& lines) {
      std::size_t n = 0;
      for (const auto& l : lines)
        for (const Vec3d& p : l) n += std::isfinite(to_aretes.distance(p, 1.0)) && !std::isfinite(to_outline.distance(p, 2.0));
      return static_cast<double>(n);
    };
    const double sharp_aretes = along_aretes(sharp), thin_aretes = along_aretes(thin);
    ASSERT_GT(thin_aretes, 0);
    EXPECT_LE(sharp_aretes, 0.15 * (sharp_aretes + thin_aretes)) << sharp_aretes << " of " << sharp_aretes + thin_aretes;  // 0.05 / 0.01
  }
}

TEST(StoneToolLines, NoisyScanStillFindsThem) {
  // Noise of +-0.05 mm along the normal (a quarter of the 0.21 mm spacing, like a 0.05 mm scanner).
  const sample::StoneTool tool = sample::make_stone_tool(2);
  sample::SampleOptions o;
  o.points = 100000;
  o.seed = 2;
  o.noise = 0.05;
  const Extracted e = extract(sample::sample_stone_tool(tool, o));
  const Score s = score(e, sample::ridge_curves(tool, 0.5), 1.0);
  SCOPED_TRACE(::testing::Message() << "seed 2, noise 0.05 mm, sigma " << e.lines.report.sigma);
  EXPECT_GE(s.recall, 0.85) << s.recall;
  EXPECT_GE(s.precision, 0.90) << s.precision;
}

TEST(BoxLines, TheTwelveEdgesAndNothingElse) {
  // A 40 x 30 x 20 box: every edge within 1.5 spacings of a ridge line, no ridge point farther
  // than 3 spacings from an edge, no valleys. Local growing finds the edges along all three axes;
  // the paper's slabs need all three named (its default, xy, skips the edges along z).
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 4;
  const Vec3d size(40, 30, 20);
  const Extracted e = extract(sample::sample_box(size, o));
  std::vector<std::vector<Vec3d>> edges;
  const Vec3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int s1 : {-1, 1})
      for (int s2 : {-1, 1}) {
        std::vector<Vec3d> edge;
        for (double t = -1; t <= 1.0001; t += 0.01) {
          Vec3d p;
          p[axis] = t * h[axis];
          p[(axis + 1) % 3] = s1 * h[(axis + 1) % 3];
          p[(axis + 2) % 3] = s2 * h[(axis + 2) % 3];
          edge.push_back(p);
        }
        edges.push_back(edge);
      }
  // The corners are rounded off by the neighbourhoods: score the middle 80% of each edge.
  std::vector<std::vector<Vec3d>> middles;
  for (const auto& edge : edges) middles.emplace_back(edge.begin() + 20, edge.end() - 20);
  const Score recall = score(e, middles, 1.5 * e.spacing + 0.3);
  const Score precision = score(e, edges, 3 * e.spacing + 0.3);
  EXPECT_GE(recall.recall, 0.95);
  EXPECT_GE(precision.precision, 0.97);
  for (const auto& l : e.lines.lines) EXPECT_EQ(l.type, FeatureType::ridge);
}

TEST(BoxLines, LinesStayOnTheEdgesUpToTheCorners) {
  // Two things took lines off a box's edges: spurs, where a crest point a few spacings out on a
  // face was the strongest across its own line direction and the line ran out to it (and closing
  // then carried on from there), and lines joined round a corner, whose one smooth B-spline cut
  // the corner. Now free ends beside the crease are cut back to it (end_trim.h) and the runs
  // between a line's corners are fitted apart (line_smoothing.h).
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 5;
  const Vec3d size(40, 30, 20);
  const Cloud box = sample::sample_box(size, o);
  std::vector<std::vector<Vec3d>> edges;
  const Vec3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int s1 : {-1, 1})
      for (int s2 : {-1, 1}) {
        Vec3d a, b;
        a[axis] = -h[axis];
        b[axis] = h[axis];
        a[(axis + 1) % 3] = b[(axis + 1) % 3] = s1 * h[(axis + 1) % 3];
        a[(axis + 2) % 3] = b[(axis + 2) % 3] = s2 * h[(axis + 2) % 3];
        edges.push_back({a, b});
      }
  const sample::PolylineDistance to_edges(edges, 1.0);
  // Mean distance of the lines (every 0.1 spacing along them) to the nearest edge, in spacings.
  auto mean_distance = [&](const Extracted& e, std::size_t* corners_cut) {
    double sum = 0;
    std::size_t n = 0;
    *corners_cut = 0;
    for (const auto& l : e.lines.lines)
      for (std::size_t k = 1; k < l.polyline.size(); ++k) {
        const Vec3d a = l.polyline[k - 1] + e.cloud.origin, b = l.polyline[k] + e.cloud.origin;
        const int steps = std::max(1, static_cast<int>((b - a).norm() / (0.1 * e.spacing)));
        for (int j = 0; j < steps; ++j) {
          const double d = to_edges.distance(a + (b - a) * (j + 0.5) / steps) / e.spacing;
          sum += d;
          ++n;
          if (d > 0.5) ++*corners_cut;
        }
      }
    return n ? sum / static_cast<double>(n) : INFINITY;
  };
  FeatureLineOptions before;
  before.corner_turn_deg = 0;
  before.trim_off_crease = false;
  const Extracted kept = extract(box), smooth = extract(box, before);
  std::size_t off_kept = 0, off_smooth = 0;
  const double d_kept = mean_distance(kept, &off_kept), d_smooth = mean_distance(smooth, &off_smooth);
  SCOPED_TRACE(::testing::Message() << "mean distance to the edges: " << d_kept << " spacings (" << off_kept
                                    << " samples beyond half a spacing); without trimming and corners " << d_smooth
                                    << " (" << off_smooth << ")");
  // Measured: 0.13 spacings (1505 samples of 0.1 spacing beyond half a spacing); without trimming
  // and corners 0.46 (6377). 0.19 (2580) before the estimates kept to each point's own sheet
  // (sheets.h: 1-5 spacings from an edge, the 2 or 3 points of the other face that leave a gap
  // are left out, and the band narrows); 0.16 before the placement's surface test, which leaves a
  // few edge points at the band's middle where no sample lies near the faces' line
  // (crest_lines.h), and before copies of lines went (they lay on the edges). The placement
  // target: a quarter spacing.
  EXPECT_LT(d_kept, 0.25);
  EXPECT_GT(kept.lines.report.trimmed_points, 0u);
  EXPECT_GT(kept.lines.report.corners, 0u);
  EXPECT_EQ(smooth.lines.report.trimmed_points, 0u);
  EXPECT_EQ(smooth.lines.report.corners, 0u);
  EXPECT_LT(d_kept, 0.5 * d_smooth);
  EXPECT_LT(off_kept, off_smooth / 2);
}

TEST(FeatureLineOptionsCheck, CornerOptionsOutOfRangeAreRefusedByName) {
  const Cloud box = sample::sample_box(Vec3d(4, 3, 2), sample::SampleOptions{});
  FeatureLineOptions o;
  o.corner_turn_deg = 180;
  try {
    extract(box, o);
    FAIL() << "corner_turn_deg 180 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corner_turn_deg"), std::string::npos) << e.what();
  }
  o = FeatureLineOptions{};
  o.corner_straight = -1;
  try {
    extract(box, o);
    FAIL() << "corner_straight -1 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corner_straight"), std::string::npos) << e.what();
  }
}

TEST(PlaneLines, NoLinesAndNoError) {
  sample::SampleOptions o;
  o.points = 20000;
  o.noise = 0.001;
  const Extracted e = extract(sample::sample_plane(10, 10, o));
  EXPECT_TRUE(e.lines.lines.empty());
}

TEST(StoneToolLines, ResultsDoNotDependOnTheThreadCount) {
  const sample::StoneTool tool = sample::make_stone_tool(3);
  sample::SampleOptions o;
  o.points = 30000;
  o.seed = 3;
  const Cloud cloud = sample::sample_stone_tool(tool, o);
  set_thread_count(1);
  const Extracted one = extract(cloud);
  set_thread_count(2);
  const Extracted two = extract(cloud);
  set_thread_count(0);
  ASSERT_EQ(one.lines.lines.size(), two.lines.lines.size());
  for (std::size_t i = 0; i < one.lines.lines.size(); ++i) {
    EXPECT_EQ(one.lines.lines[i].points, two.lines.lines[i].points);
    EXPECT_EQ(one.lines.lines[i].polyline, two.lines.lines[i].polyline);
  }
}

TEST(PlateLines, RimsOfAPlateTenSpacingsThick) {
  // A 40 x 30 x 1 plate, 10 spacings thick. The planes that place a line point on its crease and
  // tell whether a free end lies beside one are fitted to the points either side of it out to 12
  // spacings (crest_lines.h): at a rim edge, the window over the plate's face also reached the
  // other face, one thickness below, and its plane came out between the two. They now take only
  // points whose normals lie within 90 degrees of the line point's own. Scored on the 8 long rim
  // edges (the middle 80% for recall), within one spacing.
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 6;
  const Vec3d size(40, 30, 1);
  const Cloud plate = sample::sample_box(size, o);
  std::vector<std::vector<Vec3d>> edges, middles;
  const Vec3d h = size / 2;
  for (int axis = 0; axis < 2; ++axis)
    for (int side : {-1, 1})
      for (double z : {-h.z(), h.z()}) {
        std::vector<Vec3d> edge;
        for (double t = -1; t <= 1.0001; t += 0.005) {
          Vec3d p;
          p[axis] = t * h[axis];
          p[1 - axis] = side * h[1 - axis];
          p.z() = z;
          edge.push_back(p);
        }
        middles.emplace_back(edge.begin() + 40, edge.end() - 40);
        edges.push_back(edge);
      }
  const Extracted e = extract(plate);
  const Score r = score(e, middles, e.spacing), p = score(e, edges, e.spacing);
  SCOPED_TRACE(::testing::Message() << "thickness " << size.z() / e.spacing << " spacings, " << e.lines.lines.size()
                                    << " lines: recall " << r.recall << ", precision " << p.precision);
  // Measured: recall 0.90, precision 0.83 (seeds 7-9: 0.92-0.94, 0.85-0.86); with the windows
  // over both faces 0.74 and 0.70. Thinner, the rim face itself is the limit: 8 spacings across
  // (recall 0.61, precision 0.59) or 6 (0.10, 0.16), the 30 nearest of each of its points reach
  // both its edges, its normals turn across its whole width, and it reads as one rounded edge.
  // (The faces themselves read flat at any thickness above about 4.5 spacings: sheets.h.)
  EXPECT_GE(r.recall, 0.85);
  EXPECT_GE(p.precision, 0.78);
}
