#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/index/kdtree.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/random_cloud.h"

using namespace cloudcurves;
using cloudcurves::test::random_cloud;

namespace {

float dist2(const Vec3f& a, const Vec3f& b) { return (a - b).squaredNorm(); }

std::vector<float> brute_knn_dist2(const Cloud& c, const Vec3f& q, std::size_t k) {
  std::vector<float> d;
  for (const auto& p : c.points) d.push_back(dist2(p, q));
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

}  // namespace

TEST(KdTree, KnnMatchesBruteForce) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Cloud cloud = random_cloud(3000, seed);
    const KdTree tree(cloud);
    test::Rng rng(seed + 100);
    for (int q = 0; q < 200; ++q) {
      const Vec3f query(rng.uniform(-1, 11), rng.uniform(-1, 11), rng.uniform(-1, 11));
      const auto got = tree.knn(query, 17);
      const auto want = brute_knn_dist2(cloud, query, 17);
      ASSERT_EQ(got.size(), want.size()) << "seed " << seed;
      for (std::size_t i = 0; i < got.size(); ++i) {
        // Compare distances, not indices: ties may be ordered either way.
        EXPECT_FLOAT_EQ(got[i].dist2, want[i]) << "seed " << seed << " query " << q << " rank " << i;
        EXPECT_FLOAT_EQ(got[i].dist2, dist2(cloud.points[got[i].index], query));
      }
    }
  }
}

TEST(KdTree, RadiusMatchesBruteForce) {
  const Cloud cloud = random_cloud(4000, 7);
  const KdTree tree(cloud);
  test::Rng rng(8);
  for (int q = 0; q < 100; ++q) {
    const Vec3f query(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10));
    const float r = static_cast<float>(rng.uniform(0.1, 2.0));
    std::vector<std::uint32_t> want;
    for (std::uint32_t i = 0; i < cloud.size(); ++i)
      if (dist2(cloud.points[i], query) <= r * r) want.push_back(i);
    auto got = tree.radius(query, r);
    for (std::size_t i = 1; i < got.size(); ++i) EXPECT_LE(got[i - 1].dist2, got[i].dist2);
    std::vector<std::uint32_t> got_idx;
    for (const auto& g : got) got_idx.push_back(g.index);
    std::sort(got_idx.begin(), got_idx.end());
    EXPECT_EQ(got_idx, want) << "query " << q << " r " << r;
  }
  EXPECT_THROW(tree.radius(Vec3f::Zero(), -1.f), Error);
  EXPECT_THROW(tree.radius(Vec3f::Zero(), std::nanf("")), Error);
}

TEST(KdTree, UnorderedRadiusFindsTheSamePoints) {
  const Cloud cloud = random_cloud(4000, 9);
  const KdTree tree(cloud);
  test::Rng rng(10);
  std::vector<Neighbour> sorted, unordered;
  for (int q = 0; q < 100; ++q) {
    const Vec3f query(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10));
    const float r = static_cast<float>(rng.uniform(0.1, 2.0));
    tree.radius(query, r, sorted);
    tree.radius_unordered(query, r, unordered);
    std::sort(unordered.begin(), unordered.end(), [](const Neighbour& a, const Neighbour& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
    });
    ASSERT_EQ(unordered.size(), sorted.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      EXPECT_EQ(unordered[i].index, sorted[i].index);
      EXPECT_EQ(unordered[i].dist2, sorted[i].dist2);
    }
  }
  EXPECT_THROW(tree.radius_unordered(Vec3f::Zero(), -1.f, unordered), Error);
}

TEST(KdTree, StridedSpacingSamplesFollowTheInputOrder) {
  // A subset of the points is strided in the order they were read, so reordering the cloud for
  // its tree (which follows the axes, so the pose) samples the same points.
  Cloud a = random_cloud(5000, 11);
  Cloud b = a;
  const KdTree plain(a);
  const KdTree reordered = index_cloud(b);
  EXPECT_EQ(median_spacing(plain, 700), median_spacing(reordered, 700));
}

TEST(KdTree, KnnAllExcludesSelfAndMatchesBruteForce) {
  const Cloud cloud = random_cloud(1500, 11);
  const KdTree tree(cloud);
  const NeighbourTable table = knn_all(tree, {8, false});
  ASSERT_EQ(table.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); i += 37) {
    auto want = brute_knn_dist2(cloud, cloud.points[i], 9);
    want.erase(want.begin());  // the point itself
    for (std::size_t j = 0; j < 8; ++j) {
      EXPECT_NE(table.row(i)[j], i);
      EXPECT_FLOAT_EQ(table.row_dist2(i)[j], want[j]);
    }
  }
  const NeighbourTable with_self = knn_all(tree, {8, true});
  for (std::size_t i = 0; i < cloud.size(); i += 37) EXPECT_EQ(with_self.row_dist2(i)[0], 0.f);
}

TEST(KdTree, KnnAllHandlesDuplicatePoints) {
  Cloud cloud = random_cloud(200, 5);
  for (int i = 0; i < 50; ++i) cloud.points.push_back(cloud.points[i]);  // exact duplicates
  const KdTree tree(cloud);
  const NeighbourTable table = knn_all(tree, {4, false});
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(table.row_dist2(i)[0], 0.f);  // its twin
    for (std::size_t j = 0; j < 4; ++j) EXPECT_NE(table.row(i)[j], i);
  }
}

TEST(KdTree, ResultsDoNotDependOnThreadCount) {
  const Cloud cloud = random_cloud(20000, 21);
  const KdTree tree(cloud);
  set_thread_count(1);
  const NeighbourTable one = knn_all(tree, {30, false});
  const double spacing_one = mean_spacing(tree);
  set_thread_count(4);
  const NeighbourTable four = knn_all(tree, {30, false});
  const double spacing_four = mean_spacing(tree);
  set_thread_count(0);
  EXPECT_EQ(one.indices, four.indices);
  EXPECT_EQ(one.dist2, four.dist2);
  EXPECT_EQ(spacing_one, spacing_four);
}

TEST(KdTree, IndexCloudReordersAndRemembersSourceOrder) {
  Cloud cloud = random_cloud(5000, 31);
  std::vector<float> tag(cloud.size());
  for (std::size_t i = 0; i < tag.size(); ++i) tag[i] = static_cast<float>(i);
  cloud.set_field("tag", tag);
  const Cloud original = cloud;
  const KdTree tree = index_cloud(cloud);
  ASSERT_EQ(cloud.input_order.size(), cloud.size());
  EXPECT_NO_THROW(cloud.validate());
  bool moved = false;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint32_t src = cloud.input_order[i];
    EXPECT_EQ(cloud.points[i], original.points[src]);
    EXPECT_EQ(cloud.field("tag")->values[i], static_cast<float>(src));
    moved |= src != i;
  }
  EXPECT_TRUE(moved);
  // The tree answers correctly on the reordered cloud.
  const auto got = tree.knn(Vec3f(5, 5, 5), 10);
  const auto want = brute_knn_dist2(cloud, Vec3f(5, 5, 5), 10);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_FLOAT_EQ(got[i].dist2, want[i]);
    EXPECT_FLOAT_EQ(dist2(cloud.points[got[i].index], Vec3f(5, 5, 5)), want[i]);
  }
}

TEST(KdTree, MeanSpacingOfAGridIsItsStep) {
  Cloud cloud;
  const float step = 0.25f;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) cloud.points.emplace_back(i * step, j * step, 0.f);
  const KdTree tree(cloud);
  EXPECT_NEAR(mean_spacing(tree), step, 1e-6);
  EXPECT_NEAR(mean_spacing(tree, 100), step, 1e-6);  // strided subset
}

TEST(KdTree, BadInputIsRefused) {
  EXPECT_THROW(KdTree(Cloud{}), Error);
  Cloud one;
  one.points = {Vec3f(1, 2, 3)};
  const KdTree tree(one);
  EXPECT_EQ(tree.knn(Vec3f::Zero(), 5).size(), 1u);
  EXPECT_THROW(knn_all(tree, {1, false}), Error);
  EXPECT_THROW(mean_spacing(tree), Error);
  EXPECT_THROW(knn_all(tree, {0, true}), Error);
  Cloud bad;
  bad.points = {Vec3f(0, 0, 0), Vec3f(std::nanf(""), 0, 0)};
  EXPECT_THROW(KdTree{bad}, Error);
  EXPECT_THROW(KdTree(one, KdTreeOptions{0}), Error);
}
