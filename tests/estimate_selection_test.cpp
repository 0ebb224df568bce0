// Neighbour selection by the angle criterion (estimate/selection.h, method.md B.2, Linsen 2001):
// the kept neighbours against a plain double-precision walk, their pairwise angles, the nearest
// always kept, s_p, alpha = 0, duplicates, bad arguments.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/selection.h>
#include "support/analytic.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::sampled;

// The tangent-plane direction of q around p, in double.
Vec3d tangent(const Vec3f& p, const Vec3f& q, const Vec3f& n) {
  const Vec3d d = (q - p).cast<double>(), nd = n.cast<double>().normalized();
  return d - d.dot(nd) * nd;
}

double angle_deg(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI; }

// The criterion as method.md B.2 states it: walk every neighbour, keep one whose angle to each kept one
// is at least alpha (no early exit, double precision).
std::vector<std::uint32_t> reference(const Cloud& c, const std::vector<Vec3f>& normals, const NeighbourIndices& nb,
                                     std::size_t i, double alpha) {
  std::vector<std::uint32_t> kept;
  std::vector<Vec3d> dirs;
  for (std::size_t j = 0; j < nb.k; ++j) {
    const std::uint32_t q = nb.row(i)[j];
    const Vec3d t = tangent(c.points[i], c.points[q], normals[i]);
    if (t.squaredNorm() <= 1e-10 * (c.points[q] - c.points[i]).cast<double>().squaredNorm()) continue;
    bool keep = true;
    for (const Vec3d& e : dirs) keep = keep && angle_deg(t, e) >= alpha;
    if (!keep) continue;
    kept.push_back(q);
    dirs.push_back(t);
  }
  return kept;
}

struct Shape {
  Indexed shape;
  NeighbourIndices nb;
  std::vector<Vec3f> normals;
  explicit Shape(Cloud c, std::size_t k = 30)
      : shape(std::move(c)), nb(find_neighbours(*shape.tree, k)), normals(estimate_normals(shape.cloud.points, nb)) {}
};

TEST(Selection, MatchesThePlainWalkAndItsProperties) {
  // A noisy torus: curved, uneven neighbourhoods.
  const Shape s(sample::sample_torus(3, 1, sampled(20000, 4, 0.02)));
  const Cloud& c = s.shape.cloud;
  for (double alpha : {35.0, 20.0, 60.0, 100.0}) {
    const KeptNeighbours kept = select_neighbours(c.points, s.normals, s.nb, alpha);
    ASSERT_EQ(kept.size(), c.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::vector<std::uint32_t> got(kept.row(i), kept.row(i) + kept.count(i));
      const std::vector<std::uint32_t> want = reference(c, s.normals, s.nb, i, alpha);
      if (got != want) {
        // Only a float/double disagreement exactly at the threshold may differ.
        ++differ;
        continue;
      }
      ASSERT_GE(got.size(), 1u);
      EXPECT_EQ(got[0], s.nb.row(i)[0]);  // the nearest is always kept (no duplicates here)
      EXPECT_LE(got.size(), static_cast<std::size_t>(360 / alpha));
      for (std::size_t a = 0; a < got.size(); ++a)
        for (std::size_t b = 0; b < a; ++b)
          EXPECT_GE(angle_deg(tangent(c.points[i], c.points[got[a]], s.normals[i]),
                              tangent(c.points[i], c.points[got[b]], s.normals[i])),
                    alpha - 1e-3);
      double far = 0;
      for (std::uint32_t q : got) far = std::max(far, (c.points[q] - c.points[i]).cast<double>().norm());
      EXPECT_NEAR(kept.spacing[i], far, 1e-6 * far);
    }
    EXPECT_LE(differ, c.size() / 10000) << "alpha " << alpha;
    EXPECT_EQ(kept.offsets.back(), kept.indices.size());
  }
}

TEST(Selection, KeptNeighboursSurroundThePoint) {
  // On a uniform plane with alpha = 35, interior points keep 6-8 neighbours whose directions
  // leave no gap of half a turn: the point lies inside their angular hull (what the criterion is
  // for). The 30 nearest alone often crowd on one side.
  const Shape s(sample::sample_plane(2, 2, sampled(20000, 5)));
  const Cloud& c = s.shape.cloud;
  const KeptNeighbours kept = select_neighbours(c.points, s.normals, s.nb, 35);
  double mean = 0;
  std::vector<double> widest;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (c.points[i].head<2>().cwiseAbs().maxCoeff() > 0.9f) continue;
    mean += kept.count(i);
    std::vector<double> angles;
    for (std::size_t m = 0; m < kept.count(i); ++m) {
      const Vec3f d = c.points[kept.row(i)[m]] - c.points[i];
      angles.push_back(std::atan2(d.y(), d.x()) * 180 / M_PI);
    }
    std::sort(angles.begin(), angles.end());
    double gap = angles.front() + 360 - angles.back();
    for (std::size_t m = 1; m < angles.size(); ++m) gap = std::max(gap, angles[m] - angles[m - 1]);
    widest.push_back(gap);
  }
  mean /= static_cast<double>(widest.size());
  EXPECT_GT(mean, 6.0);
  EXPECT_LT(mean, 8.0);
  EXPECT_LT(test::quantile(widest, 0.999), 180.0);
  EXPECT_LT(test::quantile(widest, 0.5), 2 * 35.0 + 20);
}

TEST(Selection, ZeroAngleKeepsAllButDuplicatesAndNaNNormalsKeepNone) {
  Cloud c = sample::sample_plane(1, 1, sampled(2000, 6));
  c.points.push_back(c.points[10]);  // a duplicate of point 10
  const Shape s(std::move(c), 12);
  const KeptNeighbours all = select_neighbours(s.shape.cloud.points, s.normals, s.nb, 0);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Vec3f& p = s.shape.cloud.points[i];
    std::size_t duplicates = 0;
    for (std::size_t j = 0; j < 12; ++j) duplicates += s.shape.cloud.points[s.nb.row(i)[j]] == p;
    EXPECT_EQ(all.count(i), 12 - duplicates);
    for (std::size_t m = 0; m < all.count(i); ++m) EXPECT_NE(s.shape.cloud.points[all.row(i)[m]], p);
  }
  std::vector<Vec3f> normals = s.normals;
  normals[7] = Vec3f::Constant(std::nanf(""));
  const KeptNeighbours some = select_neighbours(s.shape.cloud.points, normals, s.nb, 35);
  EXPECT_EQ(some.count(7), 0u);
  EXPECT_EQ(some.spacing[7], 0.f);
}

TEST(Selection, ThreadCountAndBadArguments) {
  const Shape s(sample::sample_torus(3, 1, sampled(20000, 7, 0.01)));
  const int before = thread_count();
  set_thread_count(1);
  const KeptNeighbours a = select_neighbours(s.shape.cloud.points, s.normals, s.nb, 35);
  set_thread_count(3);
  const KeptNeighbours b = select_neighbours(s.shape.cloud.points, s.normals, s.nb, 35);
  set_thread_count(before);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.spacing, b.spacing);
  EXPECT_NE(test::error_of([&] { select_neighbours(s.shape.cloud.points, s.normals, s.nb, 180); }).find("angle_deg=180"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { select_neighbours(s.shape.cloud.points, s.normals, s.nb, -1); }).find("angle_deg"),
            std::string::npos);
  std::vector<Vec3f> short_normals(s.normals.begin(), s.normals.end() - 1);
  EXPECT_NE(test::error_of([&] { select_neighbours(s.shape.cloud.points, short_normals, s.nb, 35); }).find("normals"),
            std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
