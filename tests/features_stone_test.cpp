// Feature lines end to end on sampled shapes with known ridges (method.md B): the knapped stone tool
// (ground-truth scar boundaries from its construction), a noisy stone tool, a box (12 edges) and
// a plane (nothing). The whole pipeline (FeaturePipeline: stray points, spacing, estimates,
// lines), all with its defaults.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_pipeline.h>
#include "support/analytic.h"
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
  // The cutting edge is sharp and drawn thick; most ridge length is sharp.
  double sharp = 0, total = 0;
  for (const auto& l : e.lines.lines) {
    double len = 0;
    for (std::size_t k = 1; k < l.polyline.size(); ++k) len += (l.polyline[k] - l.polyline[k - 1]).norm();
    total += len;
    if (l.sharp) sharp += len;
  }
  EXPECT_GT(sharp, 0.3 * total);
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
