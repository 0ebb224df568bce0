// Directed projection, PointProjection (paper and robust, fast and reference) and camera rays:
// method.md A.1-A.4.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/project/camera.h>
#include <cloudcurves/project/projection.h>
#include "support/analytic.h"
#include <cloudcurves/sample/bspline_patch.h>

#include <gtest/gtest.h>

#include "project/local_fit.h"
#include "project/moment_tree.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "support/project_shapes.h"

namespace cloudcurves {
namespace {

using sample::Rng;
using test::ray_towards;

ProjectionOptions paper_options(double h = 1.0) {
  ProjectionOptions o;
  o.method = ProjectionMethod::paper;
  o.h = h;
  return o;
}

ProjectionOptions robust_options() {
  ProjectionOptions o;
  o.method = ProjectionMethod::robust;
  return o;
}

bool is_hit(ProjectionStatus s) { return s == ProjectionStatus::converged || s == ProjectionStatus::cloud_point; }

// Clouds shared by several tests (built once).
const Cloud& patch_cloud(double noise) {
  static const Cloud thin = [] {
    sample::SampleOptions o;
    o.points = 20000;
    o.seed = 3;
    return sample::sample_bspline_patch(o);
  }();
  static const Cloud thick = [] {
    sample::SampleOptions o;
    o.points = 20000;
    o.seed = 3;
    o.noise = 2.0;
    return sample::sample_bspline_patch(o);
  }();
  return noise == 0 ? thin : thick;
}

// Rays towards random points of the paper's patch, from 0.5-20 mm away, tilted up to ~30 degrees.
std::vector<Ray> patch_rays(int count, std::uint64_t seed) {
  const auto& patch = sample::paper_test_surface();
  Rng rng(seed);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const double u = rng.uniform(0.1, 0.9), v = rng.uniform(0.1, 0.9);
    rays.push_back(ray_towards(patch.point(u, v), patch.normal(u, v), rng.uniform(0.5, 20), 0.5, rng));
  }
  return rays;
}

// ---------------------------------------------------------------------------------------------
// A.1 directed projection and A.2 weights

TEST(ProjectionDirected, ClosedFormIsWeightedCentroidOnTheLine) {
  const std::vector<Vec3d> pts{{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  const std::vector<double> w{1, 2, 3};
  const Ray vertex{{5, 5, 5}, {0, 0, -2}};  // not unit: normalised
  const DirectedProjection d = directed_projection(pts, w, vertex);
  const Vec3d centroid = (1 * pts[0] + 2 * pts[1] + 3 * pts[2]) / 6;
  EXPECT_NEAR(d.c0, 6, 1e-15);
  EXPECT_NEAR(d.point.z(), centroid.z(), 1e-12);
  EXPECT_NEAR(d.point.x(), 5, 1e-12);
  EXPECT_NEAR(d.t, 5 - centroid.z(), 1e-12);
}

TEST(ProjectionDirected, RefusesBadInput) {
  const std::vector<Vec3d> pts{{1, 0, 0}};
  EXPECT_THROW(directed_projection(pts, {1.0}, Ray{{0, 0, 0}, {0, 0, 0}}), Error);
  EXPECT_THROW(directed_projection(pts, {1.0}, Ray{{0, 0, 0}, {NAN, 0, 1}}), Error);
  EXPECT_THROW(directed_projection(pts, {1.0, 2.0}, Ray{}), Error);
  EXPECT_THROW(directed_projection(pts, {-1.0}, Ray{}), Error);
  EXPECT_THROW(directed_projection(pts, {0.0}, Ray{}), Error);
}

// method.md A.1 error bound: every point moved by at most eps with the weights kept changes t by at
// most eps (unit n).
TEST(ProjectionDirected, ErrorBoundUnderPerturbation) {
  Rng rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec3d> pts(50);
    for (auto& p : pts) p = Vec3d(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-1, 1));
    const Ray vertex{{rng.uniform(-5, 5), rng.uniform(-5, 5), 10}, -sample::uniform_unit_vector(rng)};
    std::vector<double> w(pts.size());
    for (std::size_t m = 0; m < pts.size(); ++m) w[m] = projection_weight(pts[m], vertex.origin, vertex.direction.normalized(), 1.0);
    const double eps = rng.uniform(1e-3, 1.0);
    std::vector<Vec3d> moved = pts;
    for (auto& p : moved) p += eps * rng.uniform() * sample::uniform_unit_vector(rng);
    const double t = directed_projection(pts, w, vertex).t, t2 = directed_projection(moved, w, vertex).t;
    ASSERT_LE(std::abs(t2 - t), eps * (1 + 1e-12)) << "trial " << trial << " seed 17";
  }
}

TEST(ProjectionWeight, Eq9WithLengthScale) {
  const Vec3d p(0, 0, 0), n(0, 0, 1);
  EXPECT_EQ(projection_weight(p, p, n, 1.0), 1.0);
  // |v|^2 = 4, |v x n|^2 = 4 for v = (2, 0, 0).
  EXPECT_NEAR(projection_weight({2, 0, 0}, p, n, 1.0), 1.0 / 9, 1e-15);
  EXPECT_NEAR(projection_weight({0, 0, 2}, p, n, 1.0), 1.0 / 5, 1e-15);
  EXPECT_NEAR(projection_weight({2, 0, 0}, p, n, 2.0), 1.0 / 3, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// A.3 on analytic shapes

// Plane z = 0 on a 0.25 grid (h = 1 is 4 spacings, as for the paper's 100k-point patch).
TEST(ProjectionPlane, GridRaysLandOnTheExactHit) {
  const double step = 0.25;
  const Cloud cloud = test::grid_plane(120, step);
  const ProjectionContext context(cloud);
  Rng rng(5);
  for (int i = 0; i < 60; ++i) {
    const Vec3d hit(rng.uniform(-20, 20), rng.uniform(-20, 20), 0);
    const Vec3d side(0, 0, i % 2 ? 1.0 : -1.0);
    const double distance = rng.uniform(0.1, 20);
    // Perpendicular: the paper's weighted centroid lies in the plane, so its foot on the line is the
    // hit itself. Oblique (up to ~50 degrees): the foot is off by |n . (c - hit)| <= |c - hit| sin.
    const Ray normal_ray{hit + distance * side, -side};
    const Ray oblique = ray_towards(hit, side, distance, 0.6, rng);
    for (const auto& options : {paper_options(1.0), robust_options()}) {
      const ProjectionResult r = project_point(context, normal_ray, options);
      ASSERT_TRUE(is_hit(r.status)) << to_string(options.method) << " ray " << i << " " << to_string(r.status);
      EXPECT_LE((r.point - hit).norm(), 1e-3) << to_string(options.method) << " normal ray " << i;
      const ProjectionResult o = project_point(context, oblique, options);
      ASSERT_TRUE(is_hit(o.status)) << to_string(options.method) << " oblique ray " << i;
      const double sin_angle = std::sqrt(std::max(0.0, 1 - std::pow(oblique.direction.z(), 2)));
      if (options.method == ProjectionMethod::robust) {
        EXPECT_LE((o.point - hit).norm(), 1e-3) << "oblique ray " << i;
      } else {
        EXPECT_LE((o.point - hit).norm(), step * sin_angle) << "oblique ray " << i;
      }
    }
  }
}

struct ShapeError {
  double mean = 0, max = 0;
  int hits = 0;
};

template <class Exact>
ShapeError shape_errors(const ProjectionContext& context, const std::vector<Ray>& rays, const ProjectionOptions& options,
                        Exact exact) {
  ShapeError e;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto t = exact(rays[i]);
    if (!t) continue;
    const ProjectionResult r = project_point(context, rays[i], options);
    EXPECT_TRUE(is_hit(r.status)) << "ray " << i << " " << to_string(r.status);
    const double err = (r.point - (rays[i].origin + *t * rays[i].direction)).norm();
    e.mean += err;
    e.max = std::max(e.max, err);
    ++e.hits;
  }
  e.mean /= std::max(1, e.hits);
  return e;
}

TEST(ProjectionSphere, ErrorIsAFractionOfTheSpacing) {
  sample::SampleOptions so;
  so.points = 20000;
  so.seed = 9;
  const Cloud cloud = sample::sample_sphere(50, so);
  const ProjectionContext context(cloud);
  const double s = context.spacing();
  Rng rng(21);
  std::vector<Ray> rays;
  for (int i = 0; i < 60; ++i) {
    const Vec3d u = sample::uniform_unit_vector(rng);
    rays.push_back(ray_towards(50 * u, u, rng.uniform(1, 20), 0.5, rng));
  }
  auto exact = [](const Ray& r) { return test::ray_sphere(r.origin, r.direction, Vec3d::Zero(), 50); };
  const ShapeError paper = shape_errors(context, rays, paper_options(), exact);
  const ShapeError robust = shape_errors(context, rays, robust_options(), exact);
  EXPECT_GT(paper.hits, 50);
  // Stated bounds (docs/projection.md): paper within 2 spacings (1.5 seen in 1000 rays), robust
  // within 1% of one (2e-4 seen).
  EXPECT_LE(paper.max, 2 * s);
  EXPECT_LE(paper.mean, 0.5 * s);
  EXPECT_LE(robust.max, 0.01 * s);
}

TEST(ProjectionCylinder, ErrorIsAFractionOfTheSpacing) {
  sample::SampleOptions so;
  so.points = 20000;
  so.seed = 10;
  const Cloud cloud = sample::sample_cylinder(30, 150, so);
  const ProjectionContext context(cloud);
  const double s = context.spacing();
  Rng rng(22);
  std::vector<Ray> rays;
  for (int i = 0; i < 60; ++i) {
    const double phi = rng.uniform(0, 2 * M_PI), z = rng.uniform(-50, 50);
    const Vec3d normal(std::cos(phi), std::sin(phi), 0);
    rays.push_back(ray_towards(Vec3d(30 * normal.x(), 30 * normal.y(), z), normal, rng.uniform(1, 15), 0.5, rng));
  }
  auto exact = [](const Ray& r) { return test::ray_cylinder(r.origin, r.direction, 30, 150); };
  const ShapeError paper = shape_errors(context, rays, paper_options(), exact);
  const ShapeError robust = shape_errors(context, rays, robust_options(), exact);
  EXPECT_GT(paper.hits, 50);
  EXPECT_LE(paper.max, 2 * s);
  EXPECT_LE(paper.mean, 0.5 * s);
  EXPECT_LE(robust.max, 0.01 * s);
}

// The paper's test surface against the exact (Newton) intersection, thin and thick (r = 2 mm).
TEST(ProjectionPatch, PaperAndRobustAgainstNewton) {
  const auto& patch = sample::paper_test_surface();
  for (double noise : {0.0, 2.0}) {
    const ProjectionContext context(patch_cloud(noise));
    const std::vector<Ray> rays = patch_rays(60, 31);
    auto exact = [&](const Ray& r) -> std::optional<double> {
      const auto hit = patch.intersect_line(r.origin, r.direction);
      if (!hit) return std::nullopt;
      return hit->t;
    };
    const ShapeError paper = shape_errors(context, rays, paper_options(), exact);
    const ShapeError robust = shape_errors(context, rays, robust_options(), exact);
    EXPECT_EQ(paper.hits, 60);
    if (noise == 0) {
      // Paper (N = 20k, spacing ~0.55 mm): Table 1 reports about 0.05 mm at 300k points.
      EXPECT_LE(paper.mean, 0.4 * context.spacing());
      EXPECT_LE(paper.max, 2 * context.spacing());
      EXPECT_LE(robust.max, 0.01 * context.spacing());
    } else {
      // Thick: both stay well inside the +-2 mm shell; robust averages the thickness out.
      EXPECT_LE(paper.mean, 1.2);
      EXPECT_LE(robust.mean, 0.25);
      EXPECT_LT(robust.mean, paper.mean / 3);
    }
  }
}

// From a camera's distance (200-1000 mm) the paper's iteration often ends beside the cloud; the
// robust method marches along the ray to the cloud first and still finds the exact intersection.
TEST(ProjectionPatch, RobustFromCameraDistance) {
  const auto& patch = sample::paper_test_surface();
  Rng rng(33);
  std::vector<Ray> rays;
  for (int i = 0; i < 40; ++i) {
    const double u = rng.uniform(0.1, 0.9), v = rng.uniform(0.1, 0.9);
    rays.push_back(ray_towards(patch.point(u, v), patch.normal(u, v), rng.uniform(200, 1000), 0.8, rng));
  }
  auto exact = [&](const Ray& r) -> std::optional<double> {
    const auto hit = patch.intersect_line(r.origin, r.direction);
    if (!hit) return std::nullopt;
    return hit->t;
  };
  const ProjectionContext thin(patch_cloud(0));
  const ShapeError e = shape_errors(thin, rays, robust_options(), exact);
  EXPECT_EQ(e.hits, 40);
  EXPECT_LE(e.max, 0.01 * thin.spacing());
  const ProjectionContext thick(patch_cloud(2.0));
  EXPECT_LE(shape_errors(thick, rays, robust_options(), exact).mean, 0.25);
}

// h is a length: scaling the cloud and h by s scales the paper's result by s.
TEST(ProjectionPaper, ScaleCovariantWithH) {
  const Cloud& base = patch_cloud(0);
  Cloud scaled = base;
  const double s = 4;  // a power of two keeps the float points exact
  for (auto& p : scaled.points) p *= static_cast<float>(s);
  const ProjectionContext a(base), b(scaled);
  for (const Ray& ray : patch_rays(10, 41)) {
    ProjectionOptions o = paper_options(1.0);
    const ProjectionResult r1 = project_point(a, ray, o);
    o.h = s;
    o.eps *= s;
    const ProjectionResult r2 = project_point(b, Ray{s * ray.origin, ray.direction}, o);
    ASSERT_EQ(r1.status, r2.status);
    EXPECT_NEAR((r2.point / s - r1.point).norm(), 0, 1e-9);
    EXPECT_EQ(r1.iterations, r2.iterations);
  }
}

// ---------------------------------------------------------------------------------------------
// Fast path == reference

void expect_same(const ProjectionResult& fast, const ProjectionResult& ref, double tolerance, const std::string& what) {
  ASSERT_EQ(fast.status, ref.status) << what;
  if (ref.status == ProjectionStatus::miss) {
    EXPECT_TRUE(std::isnan(fast.point.x())) << what;
    return;
  }
  EXPECT_LE((fast.point - ref.point).norm(), tolerance) << what;
  EXPECT_NEAR(fast.t, ref.t, tolerance) << what;
  if (fast.status != ProjectionStatus::iteration_cap) {
    EXPECT_EQ(fast.subcloud_size, ref.subcloud_size) << what;
  }
}

TEST(ProjectionFastPath, MatchesReferenceOnThinAndThickClouds) {
  for (double noise : {0.0, 2.0}) {
    const Cloud& cloud = patch_cloud(noise);
    const ProjectionContext context(cloud);
    const double tolerance = 1e-6 * bounding_box(cloud).diagonal();
    const std::vector<Ray> rays = patch_rays(40, 51);
    for (const auto& options : {paper_options(), robust_options()})
      for (std::size_t i = 0; i < rays.size(); ++i)
        expect_same(project_point(context, rays[i], options), project_point_reference(context, rays[i], options),
                    tolerance, std::string(to_string(options.method)) + " noise " + std::to_string(noise) + " ray " +
                                   std::to_string(i) + " seed 51");
  }
}

TEST(ProjectionFastPath, MatchesReferenceOnASphereAndForFarRandomRays) {
  sample::SampleOptions so;
  so.points = 20000;
  so.seed = 12;
  const Cloud sphere = sample::sample_sphere(40, so);
  const ProjectionContext context(sphere);
  const double tolerance = 1e-6 * bounding_box(sphere).diagonal();
  Rng rng(61);
  int hits = 0, misses = 0;
  for (int i = 0; i < 60; ++i) {
    // From 60-200 mm away in random directions: some miss, some hit the near or far side.
    // Half aimed at the sphere's inside (hits), half in random directions (mostly misses).
    const Vec3d from = rng.uniform(60, 200) * sample::uniform_unit_vector(rng);
    const Vec3d towards = i % 2 ? Vec3d(20 * sample::uniform_unit_vector(rng) - from) : sample::uniform_unit_vector(rng);
    const Ray ray{from, towards};
    for (const auto& options : {paper_options(), robust_options()}) {
      const ProjectionResult ref = project_point_reference(context, ray, options);
      expect_same(project_point(context, ray, options), ref, tolerance,
                  std::string(to_string(options.method)) + " ray " + std::to_string(i) + " seed 61");
      (ref.status == ProjectionStatus::miss ? misses : hits) += 1;
    }
  }
  EXPECT_GT(hits, 10);
  EXPECT_GT(misses, 10);
}

TEST(ProjectionFastPath, ExactSumsWithZeroOpening) {
  const ProjectionContext context(patch_cloud(2.0));
  ProjectionOptions o = paper_options();
  o.opening = 0;
  for (const Ray& ray : patch_rays(5, 71)) {
    const ProjectionResult fast = project_point(context, ray, o), ref = project_point_reference(context, ray, o);
    ASSERT_EQ(fast.status, ref.status);
    EXPECT_LE((fast.point - ref.point).norm(), 1e-9);
    EXPECT_EQ(fast.iterations, ref.iterations);
  }
}

TEST(ProjectionMomentTree, NodeMomentsMatchTheirPoints) {
  const Cloud& cloud = patch_cloud(2.0);
  const MomentTree tree(cloud, MomentTreeOptions{8});
  ASSERT_EQ(tree.size(), cloud.size());
  std::vector<int> seen(cloud.size(), 0);
  for (std::size_t i = 0; i < tree.size(); ++i) {
    ASSERT_EQ(tree.points()[i], cloud.points[tree.cloud_index()[i]]);
    ++seen[tree.cloud_index()[i]];
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  for (std::size_t id = 0; id < tree.nodes().size(); id += 97) {
    const MomentNode& node = tree.nodes()[id];
    Vec3d sum = Vec3d::Zero();
    for (std::uint32_t i = node.begin; i < node.end; ++i) sum += tree.points()[i].cast<double>();
    const Vec3d centroid = sum / node.count();
    EXPECT_LE((centroid - node.centroid).norm(), 1e-9);
    double xx = 0, radius = 0;
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const Vec3d d = tree.points()[i].cast<double>() - centroid;
      xx += d.x() * d.x();
      radius = std::max(radius, d.norm());
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(tree.points()[i][k], node.box_min[k]);
        EXPECT_LE(tree.points()[i][k], node.box_max[k]);
      }
    }
    EXPECT_NEAR(xx, node.second[0], 1e-5 * (1 + xx));
    EXPECT_GE(node.radius, radius);
    if (!node.leaf()) {
      EXPECT_EQ(tree.nodes()[id + 1].begin, node.begin);
      EXPECT_EQ(tree.nodes()[node.right].end, node.end);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Statuses and degenerate input

TEST(ProjectionStatus, RayFarFromTheCloudIsAMissWithNaN) {
  const ProjectionContext context(patch_cloud(0));
  // Parallel to the patch (y is its thin axis), 200 mm off to the side.
  const Ray ray{{-50, -200, 50}, {1, 0, 0}};
  for (const auto& options : {paper_options(), robust_options()}) {
    const ProjectionResult r = project_point(context, ray, options);
    EXPECT_EQ(r.status, ProjectionStatus::miss) << to_string(options.method);
    EXPECT_TRUE(std::isnan(r.point.x()) && std::isnan(r.t));
    // Paper: its result lies beside the cloud; robust: the line never came near (no estimate).
    if (options.method == ProjectionMethod::paper) {
      EXPECT_GT(r.nearest_distance, context.miss_distance(options));
    }
  }
}

TEST(ProjectionStatus, VertexOnACloudPointReturnsIt) {
  const Cloud& cloud = patch_cloud(0);
  const ProjectionContext context(cloud);
  const Vec3d p = cloud.points[1234].cast<double>();
  const ProjectionResult r = project_point(context, Ray{p, {0.3, -1, 0.2}}, paper_options());
  EXPECT_EQ(r.status, ProjectionStatus::cloud_point);
  EXPECT_EQ(r.point, p);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(project_point_reference(context, Ray{p, {0.3, -1, 0.2}}, paper_options()).status, ProjectionStatus::cloud_point);
}

TEST(ProjectionStatus, TinyIterationCap) {
  const ProjectionContext context(patch_cloud(0));
  ProjectionOptions o = paper_options();
  o.max_iterations = 2;
  const Ray ray = patch_rays(1, 81)[0];
  const ProjectionResult r = project_point(context, ray, o);
  EXPECT_EQ(r.status, ProjectionStatus::iteration_cap);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_TRUE(r.point.allFinite());
  EXPECT_EQ(project_point_reference(context, ray, o).status, ProjectionStatus::iteration_cap);
}

TEST(ProjectionStatus, BadArgumentsThrow) {
  const ProjectionContext context(patch_cloud(0));
  EXPECT_THROW(project_point(context, Ray{{0, 0, 0}, {0, 0, 0}}), Error);
  EXPECT_THROW(project_point(context, Ray{{0, 0, 0}, {NAN, 0, 1}}), Error);
  EXPECT_THROW(project_point(context, Ray{{INFINITY, 0, 0}, {0, 0, 1}}), Error);
  EXPECT_THROW(project_point_reference(context, Ray{{0, 0, 0}, {0, 0, 0}}), Error);
  ProjectionOptions o;
  o.h = 0;
  EXPECT_THROW(project_point(context, Ray{}, o), Error);
  o = {};
  o.max_iterations = 0;
  EXPECT_THROW(project_point(context, Ray{}, o), Error);
  o = {};
  o.opening = 2;
  EXPECT_THROW(project_point(context, Ray{}, o), Error);
  try {
    project_point(context, Ray{{0, 0, 0}, {0, 0, 0}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("project_point: ray.direction"), std::string::npos) << e.what();
  }
  std::vector<Ray> rays(3);
  rays[2].direction = Vec3d::Zero();
  try {
    project_points(context, rays);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rays[2]"), std::string::npos) << e.what();
  }
}

TEST(ProjectionContext, EmptyCloudThrowsOnePointCloudIsDefined) {
  EXPECT_THROW(ProjectionContext(Cloud{}), Error);
  Cloud one;
  one.points.emplace_back(1, 2, 3);
  const ProjectionContext context(one);
  EXPECT_EQ(context.spacing(), 0);
  // The paper's iteration ends on the foot of the perpendicular from the point onto the ray; the
  // miss distance falls back to h = 1 (no spacing), so a ray passing 0.5 away is a hit and one
  // passing 1.5 away a miss. Robust has nothing to fit and returns the paper stage's result.
  const Vec3d point(1, 2, 3), foot(1, 2.5, 3);
  for (const auto& options : {paper_options(), robust_options()}) {
    const ProjectionResult r = project_point(context, Ray{{0, 2.5, 2}, {1, 0, 1}}, options);
    EXPECT_EQ(r.status, ProjectionStatus::converged) << to_string(options.method);
    EXPECT_LE((r.point - foot).norm(), 1e-9);
    EXPECT_EQ(project_point_reference(context, Ray{{0, 2.5, 2}, {1, 0, 1}}, options).status, r.status);
    const ProjectionResult far = project_point(context, Ray{{0, 3.5, 2}, {1, 0, 1}}, options);
    EXPECT_EQ(far.status, ProjectionStatus::miss);
    if (options.method == ProjectionMethod::paper) {
      EXPECT_NEAR(far.nearest_distance, 1.5, 1e-9);
    }
  }
  // Through the point: the vertex itself is projected onto it.
  const ProjectionResult on = project_point(context, Ray{{1, 2, 0}, {0, 0, 1}}, paper_options());
  EXPECT_TRUE(is_hit(on.status));
  EXPECT_LE((on.point - Vec3d(1, 2, 3)).norm(), 1e-9);
  ProjectionContextOptions bad;
  bad.spacing = -1;
  EXPECT_THROW(ProjectionContext(one, bad), Error);
  // A borrowed k-d tree must be over the same cloud.
  const Cloud& patch = patch_cloud(0);
  const KdTree tree(patch);
  const ProjectionContext borrowed(patch, tree);
  EXPECT_EQ(&borrowed.tree(), &tree);
  EXPECT_NEAR(borrowed.spacing(), mean_spacing(tree), 1e-12);
  EXPECT_THROW(ProjectionContext(one, tree), Error);
}

TEST(ProjectionBatch, IndependentOfThreadCount) {
  const ProjectionContext context(patch_cloud(2.0));
  std::vector<Ray> rays = patch_rays(64, 91);
  rays.push_back({{-50, -200, 50}, {1, 0, 0}});  // a miss
  const int before = thread_count();
  for (const auto& options : {paper_options(), robust_options()}) {
    set_thread_count(1);
    const std::vector<ProjectionResult> one = project_points(context, rays, options);
    set_thread_count(2);
    const std::vector<ProjectionResult> two = project_points(context, rays, options);
    set_thread_count(before);
    ASSERT_EQ(one.size(), rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const ProjectionResult single = project_point(context, rays[i], options);
      EXPECT_EQ(one[i].status, two[i].status);
      EXPECT_EQ(one[i].status, single.status);
      if (single.status == ProjectionStatus::miss) continue;
      EXPECT_EQ(one[i].point, two[i].point) << i;  // bitwise
      EXPECT_EQ(one[i].point, single.point) << i;
      EXPECT_EQ(one[i].iterations, two[i].iterations);
    }
  }
}

TEST(ProjectionWorldFrame, ShiftedOriginGivesTheSameLocalAnswer) {
  Cloud shifted = patch_cloud(0);
  shifted.origin = Vec3d(4.5e6, 5.4e6, 120);  // a georeferenced scan
  const ProjectionContext a(patch_cloud(0)), b(shifted);
  const Ray world{shifted.origin + Vec3d(100, -10, 50), {0, 1, 0}};
  const ProjectionResult rb = project_point(b, world_to_local(world, shifted.origin), robust_options());
  const ProjectionResult ra = project_point(a, Ray{Vec3d(100, -10, 50), {0, 1, 0}}, robust_options());
  ASSERT_TRUE(is_hit(rb.status));
  EXPECT_EQ(ra.point, rb.point);
  EXPECT_NEAR((shifted.origin + rb.point - world.origin).norm(), rb.t, 1e-6);
}

TEST(ProjectionLocalFit, DegenerateNeighbourhoodsAndReference) {
  Cloud line;
  for (int i = 0; i < 20; ++i) line.points.emplace_back(static_cast<float>(i), 0.f, 0.f);
  const KdTree tree(line);
  const LocalFitResult r = intersect_local_fit(tree, Ray{{5, 0, 3}, {0, 0, -1}}, 3.0);
  EXPECT_EQ(r.status, LocalFitStatus::degenerate);
  EXPECT_TRUE(std::isnan(r.point.x()));
  // On a thick cloud the fit widens its neighbourhood and agrees with the brute-force version.
  const Cloud& thick = patch_cloud(2.0);
  const KdTree thick_tree(thick);
  for (const Ray& ray : patch_rays(5, 101)) {
    const double t0 = 10.0;
    const LocalFitResult fast = intersect_local_fit(thick_tree, ray, t0), ref = intersect_local_fit_reference(thick, ray, t0);
    ASSERT_EQ(fast.status, ref.status);
    EXPECT_LE(std::abs(fast.t - ref.t), 1e-9);
    EXPECT_GT(fast.neighbours, 32u);
    EXPECT_GT(fast.residual_rms, 0.5);  // uniform +-2 mm noise: RMS 2/sqrt(3) ~ 1.15 mm
  }
  LocalFitOptions bad;
  bad.neighbours = 2;
  EXPECT_THROW(intersect_local_fit(thick_tree, Ray{}, 0, bad), Error);
}

// ---------------------------------------------------------------------------------------------
// A.4 camera rays

struct Camera {
  test::Mat16 view, projection;
  Viewport viewport;
};

Camera perspective_camera() {
  return {test::to_array(test::look_at({300, 200, 400}, {120, 20, 50}, {0, 0, 1})),
          test::to_array(test::perspective(45, 800.0 / 600.0, 0.1, 5000)), Viewport{0, 0, 800, 600}};
}

Camera orthographic_camera() {
  return {test::to_array(test::look_at({120, -400, 50}, {120, 20, 50}, {0, 0, 1})),
          test::to_array(test::orthographic(-200, 200, -150, 150, 1, 2000)), Viewport{10, 20, 800, 600}};
}

TEST(CameraRay, RayThroughThePixelOfAPointHitsIt) {
  Rng rng(111);
  for (const Camera& cam : {perspective_camera(), orthographic_camera()}) {
    for (int i = 0; i < 50; ++i) {
      const Vec3d x(rng.uniform(50, 190), rng.uniform(0, 40), rng.uniform(0, 100));
      const Vec3d px = world_to_pixel(cam.view, cam.projection, cam.viewport, x);
      EXPECT_GE(px.x(), cam.viewport.x);
      EXPECT_LE(px.x(), cam.viewport.x + cam.viewport.width);
      const CameraRay r = camera_ray(cam.view, cam.projection, cam.viewport, px.x(), px.y());
      EXPECT_NEAR(r.ray.direction.norm(), 1, 1e-12);
      const Vec3d d = x - r.ray.origin;
      EXPECT_GT(d.dot(r.ray.direction), 0);  // in front of the near plane
      EXPECT_LE((d - d.dot(r.ray.direction) * r.ray.direction).norm(), 1e-6) << "point " << i;
    }
  }
}

TEST(CameraRay, CentrePixelIsTheViewDirectionAndYPointsDown) {
  const Camera cam = perspective_camera();
  const Vec3d eye(300, 200, 400), target(120, 20, 50);
  const CameraRay c = camera_ray(cam.view, cam.projection, cam.viewport, 400, 300);
  EXPECT_LE((c.ray.direction - (target - eye).normalized()).norm(), 1e-12);
  EXPECT_NEAR((c.near_point - eye).norm(), 0.1, 1e-9);
  EXPECT_NEAR((c.far_point - eye).norm(), 5000, 1e-6);
  // The top row of the window looks above the centre (up is +z here).
  const CameraRay top = camera_ray(cam.view, cam.projection, cam.viewport, 400, 0);
  EXPECT_GT(top.ray.direction.z(), c.ray.direction.z());
  // Orthographic: every ray is parallel to the view direction.
  const Camera ortho = orthographic_camera();
  for (double px : {10.0, 300.0, 810.0}) {
    const CameraRay o = camera_ray(ortho.view, ortho.projection, ortho.viewport, px, 100);
    EXPECT_LE((o.ray.direction - Vec3d(0, 1, 0)).norm(), 1e-12);
  }
  const CameraRay oc = camera_ray(ortho.view, ortho.projection, ortho.viewport, 410, 320);
  EXPECT_LE((oc.near_point - Vec3d(120, -399, 50)).norm(), 1e-9);
}

TEST(CameraRay, BadMatricesAndViewportsThrow) {
  const Camera cam = perspective_camera();
  test::Mat16 zero{};
  EXPECT_THROW(camera_ray(zero, cam.projection, cam.viewport, 1, 1), Error);
  EXPECT_THROW(camera_ray(cam.view, zero, cam.viewport, 1, 1), Error);
  EXPECT_THROW(camera_ray(cam.view, cam.projection, Viewport{0, 0, 0, 600}, 1, 1), Error);
  EXPECT_THROW(camera_ray(cam.view, cam.projection, Viewport{0, 0, 800, -1}, 1, 1), Error);
  EXPECT_THROW(camera_ray(cam.view, cam.projection, cam.viewport, NAN, 1), Error);
  test::Mat16 nan_view = cam.view;
  nan_view[5] = NAN;
  EXPECT_THROW(camera_ray(nan_view, cam.projection, cam.viewport, 1, 1), Error);
}

// A click on the camera image of a cloud point projects onto the cloud near that point.
TEST(CameraRay, ClickOnThePatchProjectsOntoIt) {
  const Cloud& cloud = patch_cloud(0);
  const ProjectionContext context(cloud);
  const Camera cam = perspective_camera();
  const Vec3d target = cloud.points[777].cast<double>();
  const Vec3d px = world_to_pixel(cam.view, cam.projection, cam.viewport, target);
  const CameraRay click = camera_ray(cam.view, cam.projection, cam.viewport, px.x(), px.y());
  const ProjectionResult r = project_point(context, world_to_local(click.ray, cloud.origin), robust_options());
  ASSERT_TRUE(is_hit(r.status)) << to_string(r.status);
  EXPECT_LE((r.point - target).norm(), 2 * context.spacing());
}

}  // namespace
}  // namespace cloudcurves
