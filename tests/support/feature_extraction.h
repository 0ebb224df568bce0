#pragma once
// Feature extraction for tests: the pipeline's lines of a cloud with its spacing, noise added to a
// cloud, the drawn length where a predicate holds, and the crest options the pipeline uses.
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <random>

#include "support/crease_truth.h"

namespace cloudcurves::test {

struct Extraction {
  FeatureLines lines;
  double spacing = 0;
  Vec3d origin = Vec3d::Zero();
};

inline Extraction extract(Cloud cloud, const FeatureLineOptions& options = {}) {
  Extraction r;
  const KdTree tree = index_cloud(cloud);
  FeaturePipeline pipeline(cloud, tree);
  r.lines = pipeline.extract(CurvatureOptions{}, options);
  r.spacing = pipeline.spacing();
  r.origin = cloud.origin;
  return r;
}

// Gaussian noise of `sigma` on every coordinate.
inline Cloud with_noise(Cloud cloud, double sigma, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<float> normal(0, static_cast<float>(sigma));
  for (Vec3f& p : cloud.points) p += Vec3f(normal(random), normal(random), normal(random));
  return cloud;
}

// The pipeline's crest options at its default slice (2 spacings) and crest radius (3 slices):
// the side windows reach from 1.5 to 12 spacings across.
inline CrestOptions crease_options(double spacing) {
  CrestOptions o;
  o.slice = 2 * spacing;
  o.suppress_radius = 3 * o.slice;
  o.max_link = 4 * o.slice;
  return o;
}

inline double sampled_spacing(const Cloud& cloud) {
  const KdTree tree(cloud);
  return median_spacing(tree);
}

// Line length, in spacings, whose segments' middles (world coordinates) satisfy `where`.
template <class Where>
double length_where(const Extraction& r, Where where) {
  double length = 0;
  for (const auto& line : polylines(r.lines, r.origin))
    for (std::size_t k = 1; k < line.size(); ++k)
      if (where(0.5 * (line[k] + line[k - 1]))) length += (line[k] - line[k - 1]).norm();
  return length / r.spacing;
}

}  // namespace cloudcurves::test
