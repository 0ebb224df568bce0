// Feature lines end to end on the thin biface (make_biface): two faces a few millimetres apart
// meeting in a sharp outline, flaked from both sides, with shallow aretes. Its exact ridges are
// the truth; the whole pipeline runs with its defaults.
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/sample/biface.h>
#include <cloudcurves/sample/stone_tool.h>
#include <gtest/gtest.h>

#include <cmath>

#include "support/ridge_score.h"

using namespace cloudcurves;

namespace {

struct BifaceRun {
  double ridge_f1 = 0, ridge_length = 0, valley_length = 0;
  std::size_t faces = 0, outward = 0;  // points at least 3 mm off the mid-plane, and those whose normal points out
};

BifaceRun run(std::uint64_t seed, double gaussian_noise) {
  const sample::StoneTool tool = sample::make_biface(seed);
  sample::SampleOptions o;
  o.points = 150000;
  o.seed = seed;
  o.normals = true;
  o.noise = gaussian_noise;
  o.noise_model = sample::NoiseModel::gaussian;
  Cloud cloud = sample::sample_stone_tool(tool, o);
  const KdTree tree = index_cloud(cloud);
  FeaturePipeline pipeline(cloud, tree);
  const CurvatureField& f = pipeline.field(CurvatureOptions{});
  BifaceRun r;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const std::size_t i = pipeline.kept_to_cloud()[k];
    if (std::abs(cloud.world(i).z()) < 3) continue;
    ++r.faces;
    r.outward += f.normals[k].dot(cloud.normals[i]) > 0;
  }
  const FeatureLines lines = pipeline.extract(CurvatureOptions{}, FeatureLineOptions{});
  std::vector<std::vector<Vec3d>> ridges;
  for (const FeatureLine& l : lines.lines) {
    double length = 0;
    for (std::size_t k = 1; k < l.polyline.size(); ++k) length += (l.polyline[k] - l.polyline[k - 1]).norm();
    (l.type == FeatureType::ridge ? r.ridge_length : r.valley_length) += length;
    if (l.type != FeatureType::ridge) continue;
    std::vector<Vec3d> world;
    for (const Vec3d& p : l.polyline) world.push_back(cloud.origin + p);
    ridges.push_back(std::move(world));
  }
  const test::RidgeScore s = test::ridge_recall_precision(ridges, sample::ridge_curves(tool, 0.25), 0.5);
  r.ridge_f1 = s.recall + s.precision > 0 ? 2 * s.recall * s.precision / (s.recall + s.precision) : 0;
  return r;
}

}  // namespace

TEST(BifaceLines, RidgesOfBothFacesAreRidges) {
  // Every normal 3 mm or more off the mid-plane points out (so no face's ridges turn into
  // valleys), the ridges are found within 0.5 mm, and valleys are a trace.
  const BifaceRun r = run(1, 0);
  EXPECT_GE(static_cast<double>(r.outward), 0.99 * static_cast<double>(r.faces)) << r.outward << " of " << r.faces;
  EXPECT_GE(r.ridge_f1, 0.85);
  EXPECT_LE(r.valley_length, 0.05 * r.ridge_length);
}

TEST(BifaceLines, NoisyScanStillFindsThem) {
  // Gaussian noise of 0.05 mm (about half the spacing), as a good structured-light scanner.
  const BifaceRun r = run(2, 0.05);
  EXPECT_GE(static_cast<double>(r.outward), 0.99 * static_cast<double>(r.faces)) << r.outward << " of " << r.faces;
  EXPECT_GE(r.ridge_f1, 0.85);
  EXPECT_LE(r.valley_length, 0.05 * r.ridge_length);
}
