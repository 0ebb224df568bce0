// Part A on real scans: CGAL's point sets from Debian's libcgal-demo package (kitten: a scanned
// figurine, ball: a scanned part with segments, b9_training: airborne LiDAR in georeferenced
// coordinates). scripts/test.sh fetches them with scripts/cgal_data.sh and passes the folder in
// CLOUDCURVES_CGAL_DATA_DIR; without it these tests are skipped. There is no exact surface, so the
// tests check what must hold anyway: a ray through a cloud point comes back at that point, within
// the scan's noise; a ray from far above stops at the first surface it meets; drawn curves lie on
// the cloud.
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/project/projection.h>
#include <cloudcurves/sample/random.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cgal_data.h"
#include "support/temp_dir.h"

using namespace cloudcurves;

namespace {

std::string data_file(const std::string& relative) { return test::cgal_data_file(relative); }


// Unit normal of the plane through the k nearest points of point i (PCA), sign arbitrary.
Vec3d pca_normal(const Cloud& cloud, const KdTree& tree, std::size_t i, std::size_t k = 16) {
  const auto nn = tree.knn(cloud.points[i], k);
  Vec3d mean = Vec3d::Zero();
  for (const auto& n : nn) mean += cloud.points[n.index].cast<double>();
  mean /= static_cast<double>(nn.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& n : nn) {
    const Vec3d d = cloud.points[n.index].cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  return eig.eigenvectors().col(0);
}

// Rays through random cloud points q from 3 spacings off along the local normal (either side),
// tilted up to 20 degrees: the robust projection must come back at q. Returns the fraction that
// did (within 2 spacings).
double near_rays_come_back(const Cloud& cloud, int count, std::uint64_t seed) {
  const KdTree tree(cloud);
  const ProjectionContext context(cloud);
  const double spacing = context.spacing();
  sample::Rng rng(seed);
  int back = 0;
  for (int r = 0; r < count; ++r) {
    const std::size_t i = rng.below(cloud.size());
    const Vec3d q = cloud.points[i].cast<double>();
    Vec3d n = pca_normal(cloud, tree, i);
    if (rng.uniform() < 0.5) n = -n;
    const Vec3d dir = -(n + std::tan(20 * M_PI / 180) * rng.uniform() * sample::uniform_unit_vector(rng)).normalized();
    const ProjectionResult res = project_point(context, Ray{q - 3 * spacing * dir, dir});
    if (res.status == ProjectionStatus::converged && (res.point - q).norm() < 2 * spacing) ++back;
  }
  return static_cast<double>(back) / count;
}

// Camera clicks: rays from twice the cloud's diagonal away, in random directions, at random cloud
// points q that are visible from there (no cloud point within 1.5 spacings of the ray before q,
// checked by brute force): the projection must land on q. Returns the fraction that did.
double visible_points_are_hit(const Cloud& cloud, int count, std::uint64_t seed) {
  const ProjectionContext context(cloud);
  const double spacing = context.spacing();
  const Box3d box = bounding_box(cloud);
  const Vec3d centre = 0.5 * (box.min + box.max) - cloud.origin;
  sample::Rng rng(seed);
  int tried = 0, hit = 0;
  while (tried < count) {
    const Vec3d q = cloud.points[rng.below(cloud.size())].cast<double>();
    const Vec3d origin = centre + 2 * box.diagonal() * sample::uniform_unit_vector(rng);
    const Vec3d dir = (q - origin).normalized();
    const double length = (q - origin).norm();
    bool visible = true;
    for (std::size_t j = 0; j < cloud.size() && visible; ++j) {
      const Vec3d v = cloud.points[j].cast<double>() - origin;
      const double t = v.dot(dir);
      if (t > 0 && t < length - 3 * spacing && (v - t * dir).norm() < 1.5 * spacing) visible = false;
    }
    if (!visible) continue;
    ++tried;
    const ProjectionResult res = project_point(context, Ray{origin, dir});
    if (res.status != ProjectionStatus::miss && (res.point - q).norm() < 2 * spacing) ++hit;
  }
  return static_cast<double>(hit) / count;
}

void expect_scan_projections(const std::string& file, double near_rate, double far_rate) {
  const std::string path = data_file(file);
  if (path.empty()) GTEST_SKIP() << "CLOUDCURVES_CGAL_DATA_DIR is not set or lacks " << file;
  const ReadResult r = read_cloud(path);
  EXPECT_GE(near_rays_come_back(r.cloud, 300, 11), near_rate) << file;
  EXPECT_GE(visible_points_are_hit(r.cloud, 300, 12), far_rate) << file;
}

}  // namespace

// The rates asserted are a little below those measured (kitten 0.97 / 0.99, ball 1.0 / 0.99,
// hippo 0.99 / 0.96). The misses are rays near silhouettes and thin parts of these coarse scans
// (kitten: 5,210 points, hippo: 6,104), where a second sheet lies within a few spacings.
TEST(RealData, KittenScanRaysLandOnTheirPoints) { expect_scan_projections("points_3/kitten.xyz", 0.95, 0.97); }
TEST(RealData, BallScanRaysLandOnTheirPoints) { expect_scan_projections("points_3/ball.ply", 0.98, 0.97); }
TEST(RealData, HippoScanRaysLandOnTheirPoints) { expect_scan_projections("points_3/hippo1.ply", 0.97, 0.94); }

TEST(RealData, GeoreferencedLidarRaysFromAbove) {
  // Airborne LiDAR in georeferenced coordinates (x ~ 596,700, y ~ 243,700): the reader shifts the
  // cloud into a local frame; rays are given in world coordinates, as the CLI takes them. Where
  // the ray passes through vegetation the fit averages canopy and ground (docs/projection.md), so
  // the test asks only that the hit lies on the vertical through the target, within the vertical
  // extent of the points around that line (never in the air above them nor under them).
  const std::string path = data_file("points_3/b9_training.ply");
  if (path.empty()) GTEST_SKIP() << "CLOUDCURVES_CGAL_DATA_DIR is not set or lacks b9_training.ply";
  const ReadResult r = read_cloud(path);
  const Cloud& cloud = r.cloud;
  ASSERT_GT(cloud.origin.cwiseAbs().maxCoeff(), 1e5);
  const ProjectionContext context(cloud);
  const double spacing = context.spacing();
  sample::Rng rng(5);
  int hits = 0, inside = 0;
  const int count = 150;
  for (int k = 0; k < count; ++k) {
    const Vec3d target = cloud.world(rng.below(cloud.size()));
    const Ray world_ray{target + Vec3d(0, 0, 500), Vec3d(0, 0, -1)};
    const ProjectionResult res = project_point(context, world_to_local(world_ray, cloud.origin));
    if (res.status == ProjectionStatus::miss) continue;
    ++hits;
    const Vec3d hit = cloud.origin + res.point;
    EXPECT_NEAR(hit.x(), target.x(), 1e-6);
    EXPECT_NEAR(hit.y(), target.y(), 1e-6);
    double low = INFINITY, high = -INFINITY;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3d p = cloud.world(i);
      if (std::hypot(p.x() - target.x(), p.y() - target.y()) < 2 * spacing) {
        low = std::min(low, p.z());
        high = std::max(high, p.z());
      }
    }
    if (hit.z() >= low - spacing && hit.z() <= high + spacing) ++inside;
  }
  EXPECT_GE(hits, count * 98 / 100);
  // Measured: 141 of 150 (the rest are where the fit grew to 1,024 neighbours in vegetation).
  EXPECT_GE(inside, hits * 92 / 100);
}

#ifdef CLOUDCURVES_CLI
TEST(RealData, CliDrawsSmoothSplinesOnTheKitten) {
  const std::string path = data_file("points_3/kitten.xyz");
  if (path.empty()) GTEST_SKIP() << "CLOUDCURVES_CGAL_DATA_DIR is not set or lacks kitten.xyz";
  test::TempDir dir;
  // Three style lines between cloud points, the design vertices 10 spacings off the surface.
  ReadResult r = read_cloud(path);
  const KdTree tree(r.cloud);
  const double spacing = mean_spacing(tree);
  Vec3d centroid = Vec3d::Zero();
  for (const Vec3f& p : r.cloud.points) centroid += p.cast<double>();
  centroid /= static_cast<double>(r.cloud.size());
  sample::Rng rng(2);
  nlohmann::json design;
  for (int c = 0; c < 3; ++c) {
    nlohmann::json vertices = nlohmann::json::array(), directions = nlohmann::json::array();
    for (int v = 0; v < 4; ++v) {
      const std::size_t i = rng.below(r.cloud.size());
      Vec3d n = pca_normal(r.cloud, tree, i);
      if (n.dot(r.cloud.points[i].cast<double>() - centroid) < 0) n = -n;  // roughly outward
      const Vec3d p = r.cloud.world(i) + 10 * spacing * n;
      vertices.push_back({p.x(), p.y(), p.z()});
      directions.push_back({-n.x(), -n.y(), -n.z()});
    }
    design["polylines"].push_back({{"id", "line" + std::to_string(c)}, {"vertices", vertices}, {"directions", directions}});
  }
  std::ofstream(dir.path("design.json")) << design.dump();
  // Projected splines lie on the cloud; smooth ones trade some closeness for smoothness (gamma).
  for (const auto& [mode, within_spacings] : {std::pair<std::string, double>{"spline", 2}, {"smooth-spline", 4}}) {
    SCOPED_TRACE(mode);
    const std::string command = std::string(CLOUDCURVES_CLI) + " -q draw " + path + " --design " +
                                dir.path("design.json") + " --mode " + mode + " -o " + dir.path("curves.json") + " 2>&1";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
    const nlohmann::json out = nlohmann::json::parse(test::read_text(dir.path("curves.json")));
    ASSERT_EQ(out["curves"].size(), 3u);
    std::size_t points = 0, on_cloud = 0;
    for (const auto& curve : out["curves"]) {
      for (const auto& p : curve["points"]) {
        const Vec3f local = (Vec3d(p[0], p[1], p[2]) - r.cloud.origin).cast<float>();
        ++points;
        if (std::sqrt(tree.knn(local, 1)[0].dist2) < within_spacings * spacing) ++on_cloud;
      }
    }
    EXPECT_GT(points, 30u);
    EXPECT_GE(on_cloud, points * 98 / 100);
  }
}
#endif
