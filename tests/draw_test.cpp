// Drawing curves onto clouds (draw/): Definitions 2-6 of method.md A.5-A.7 on sampled planes, spheres
// and cylinders with exact answers, the smooth projection's limits (g = 0, g = 1) and
// monotonicity, miss handling and bad input.
#include <cloudcurves/core/error.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/smooth_projection.h>
#include "support/analytic.h"
#include <cloudcurves/spline/interpolate.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "support/random_cloud.h"

namespace cloudcurves {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A cloud with its projection context, built once per shape for the whole suite.
struct Shape {
  Cloud cloud;
  std::unique_ptr<ProjectionContext> context;
  explicit Shape(Cloud c) : cloud(std::move(c)), context(std::make_unique<ProjectionContext>(cloud)) {}
  double spacing() const { return context->spacing(); }
};

sample::SampleOptions points(std::size_t n, std::uint64_t seed, double noise = 0) {
  sample::SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.noise = noise;
  return o;
}

const Shape& sphere() {  // radius 1
  static const Shape s(sample::sample_sphere(1.0, points(20000, 11)));
  return s;
}
const Shape& cylinder() {  // radius 1, z in [-2, 2]
  static const Shape s(sample::sample_cylinder(1.0, 4.0, points(30000, 12)));
  return s;
}
const Shape& plane() {  // z = 0, [-1, 1]^2
  static const Shape s(sample::sample_plane(2.0, 2.0, points(20000, 13)));
  return s;
}
const Shape& noisy_plane() {  // z = 0 +- 0.002 (about a third of the spacing)
  static const Shape s(sample::sample_plane(2.0, 2.0, points(20000, 14, 0.002)));
  return s;
}
const Shape& holed_plane() {  // z = 0, [-1, 1]^2 without the disc |(x, y)| < 0.3
  static const Shape s([] {
    const Cloud full = sample::sample_plane(2.0, 2.0, points(20000, 15));
    Cloud c;
    for (const Vec3f& p : full.points)
      if (p.head<2>().norm() >= 0.3f) c.points.push_back(p);
    return c;
  }());
  return s;
}

// Vertices on a circle of radius 2 around the sphere's centre, pointing at it, spanning `degrees`
// in the plane spanned by a and b.
DesignPolyline sphere_arc(int vertices, double degrees, const Vec3d& a = Vec3d(1, 0, 0.3),
                          const Vec3d& b = Vec3d(0, 1, 0.5)) {
  const Vec3d e1 = a.normalized(), e2 = (b - b.dot(e1) * e1).normalized();
  DesignPolyline d;
  for (int i = 0; i < vertices; ++i) {
    const double t = degrees * M_PI / 180.0 * i / (vertices - 1);
    const Vec3d u = std::cos(t) * e1 + std::sin(t) * e2;
    d.vertices.push_back(2.0 * u);
    d.directions.push_back(-u);
  }
  return d;
}

// A wiggly helix around the cylinder, each vertex pointing at the axis.
DesignPolyline cylinder_helix(int vertices) {
  DesignPolyline d;
  for (int i = 0; i < vertices; ++i) {
    const double a = 2.6 * i / (vertices - 1), z = -1.2 + 2.4 * i / (vertices - 1) + 0.2 * std::sin(5.0 * a);
    d.vertices.emplace_back(2 * std::cos(a), 2 * std::sin(a), z);
    d.directions.emplace_back(-std::cos(a), -std::sin(a), 0);
  }
  return d;
}

double length(const std::vector<Vec3d>& pts) {
  double l = 0;
  for (std::size_t k = 1; k < pts.size(); ++k) l += (pts[k] - pts[k - 1]).norm();
  return l;
}
double length2(const std::vector<Vec3d>& pts) {
  double l = 0;
  for (std::size_t k = 1; k < pts.size(); ++k) l += (pts[k] - pts[k - 1]).squaredNorm();
  return l;
}

void expect_well_formed(const DrawnCurve& c) {
  ASSERT_NE(c.status, CurveStatus::failed);
  const std::size_t n = c.points.size();
  ASSERT_GE(n, 2u);
  EXPECT_EQ(c.directions.size(), n);
  EXPECT_EQ(c.node_status.size(), n);
  EXPECT_EQ(c.offsets.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_TRUE(c.points[k].allFinite()) << k;
    EXPECT_NEAR(c.directions[k].norm(), 1.0, 1e-12) << k;
    EXPECT_NE(c.node_status[k], ProjectionStatus::miss) << k;
  }
}

// ------------------------------------------------------------------------------------------
// Definition 4, the solver itself

TEST(DrawSmoothProjection, LimitsOfGammaOnSyntheticRays) {
  // Vertical rays over evenly spaced x with random t*: g = 0 keeps t*, g = 1 puts every node on
  // the straight segment between the fixed end nodes.
  test::Rng rng(3);
  const std::size_t K = 40;
  std::vector<Ray> rays(K);
  std::vector<double> t_star(K);
  for (std::size_t k = 0; k < K; ++k) {
    rays[k] = {Vec3d(0.1 * k, 0.3, 1.0 + rng.uniform(-0.2, 0.2)), Vec3d(0, 0, -2)};  // not unit
    t_star[k] = 1.0 + rng.uniform(-0.05, 0.05);
  }
  const SmoothProjection g0 = smooth_projection(rays, t_star, 0.0);
  for (std::size_t k = 0; k < K; ++k) EXPECT_EQ(g0.t[k], t_star[k]);
  const SmoothProjection g1 = smooth_projection(rays, t_star, 1.0);
  const Vec3d a = g1.points.front(), b = g1.points.back();
  EXPECT_EQ(a, rays.front().origin + t_star.front() * Vec3d(0, 0, -1));
  for (std::size_t k = 0; k < K; ++k) {
    const double u = static_cast<double>(k) / (K - 1);
    EXPECT_LT((g1.points[k] - ((1 - u) * a + u * b)).norm(), 1e-12) << k;
  }
  // Fixed interior nodes keep their t*.
  std::vector<bool> fixed(K, false);
  fixed[10] = fixed[25] = true;
  const SmoothProjection gf = smooth_projection(rays, t_star, 0.7, fixed);
  EXPECT_EQ(gf.t[10], t_star[10]);
  EXPECT_EQ(gf.t[25], t_star[25]);
  EXPECT_NE(gf.t[11], t_star[11]);
}

TEST(DrawSmoothProjection, BadInputThrows) {
  const std::vector<Ray> rays{{Vec3d(0, 0, 1), Vec3d(0, 0, -1)}, {Vec3d(1, 0, 1), Vec3d(0, 0, -1)},
                              {Vec3d(2, 0, 1), Vec3d(0, 0, -1)}};
  const std::vector<double> t{1, 1, 1};
  EXPECT_NE(error_of([&] { smooth_projection(rays, t, 1.5); }).find("gamma=1.5"), std::string::npos);
  EXPECT_NE(error_of([&] { smooth_projection(rays, t, -0.1); }).find("gamma=-0.1"), std::string::npos);
  EXPECT_NE(error_of([&] { smooth_projection(rays, t, kNaN); }).find("gamma=nan"), std::string::npos);
  EXPECT_NE(error_of([&] { smooth_projection(rays, {1, 1}, 0.5); }).find("t_star has 2"), std::string::npos);
  std::vector<Ray> bad = rays;
  bad[1].direction = Vec3d::Zero();
  EXPECT_NE(error_of([&] { smooth_projection(bad, t, 0.5); }).find("rays[1].direction"), std::string::npos);
  EXPECT_NE(error_of([&] { smooth_projection({rays[0]}, {1}, 0.5); }).find("needs at least 2"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Definitions 2 and 3

TEST(DrawExplicit, SamplesEveryEdgeEvenlyAndLiesOnTheSphere) {
  const Shape& s = sphere();
  DrawOptions o;
  o.mode = DrawMode::explicit_segments;
  o.samples_per_segment = 8;
  const DrawnCurve c = draw_curve(*s.context, sphere_arc(4, 100), o);
  expect_well_formed(c);
  EXPECT_EQ(c.status, CurveStatus::complete);
  EXPECT_EQ(c.points.size(), 3u * 8 + 1);
  EXPECT_EQ(c.vertex_nodes, (std::vector<std::size_t>{0, 8, 16, 24}));
  for (const Vec3d& p : c.points) EXPECT_NEAR(p.norm(), 1.0, 0.05 * s.spacing());
  // A step length instead: pieces of at most 5 spacings along each projected edge.
  o.step_spacings = 5;
  const DrawnCurve d = draw_curve(*s.context, sphere_arc(4, 100), o);
  expect_well_formed(d);
  for (std::size_t k = 1; k < d.points.size(); ++k)
    EXPECT_LE((d.points[k] - d.points[k - 1]).norm(), 5 * s.spacing() * 1.2);  // chords of the arc
}

TEST(DrawSubdivide, TerminatesAndItsVerticesLieOnTheSphere) {
  const Shape& s = sphere();
  DrawOptions o;
  o.mode = DrawMode::subdivide;
  const DrawnCurve c = draw_curve(*s.context, sphere_arc(5, 140), o);
  expect_well_formed(c);
  EXPECT_EQ(c.status, CurveStatus::complete);
  EXPECT_FALSE(c.capped);
  EXPECT_GT(c.points.size(), 20u);  // it followed the curvature
  double worst = 0;
  for (const Vec3d& p : c.points) worst = std::max(worst, std::abs(p.norm() - 1));
  EXPECT_LT(worst, 0.05 * s.spacing());
  // Subdivision stops at the minimum length: no segment is much shorter than half of it
  // (a final segment came from halving one at least min_length long), none needlessly long.
  for (std::size_t k = 1; k < c.points.size(); ++k) {
    const double seg = (c.points[k] - c.points[k - 1]).norm();
    EXPECT_GT(seg, 0.4 * o.min_length_spacings * s.spacing()) << k;
  }
  for (std::size_t i = 0; i < 5; ++i) ASSERT_NE(c.vertex_nodes[i], DrawnCurve::npos);
}

TEST(DrawSubdivide, OnACylinderToo) {
  const Shape& s = cylinder();
  DrawOptions o;
  o.mode = DrawMode::subdivide;
  const DrawnCurve c = draw_curve(*s.context, cylinder_helix(6), o);
  expect_well_formed(c);
  EXPECT_EQ(c.status, CurveStatus::complete);
  for (const Vec3d& p : c.points) EXPECT_NEAR(p.head<2>().norm(), 1.0, 0.05 * s.spacing());
}

TEST(DrawSubdivide, AlwaysTerminatesWithinItsCaps) {
  // eps = 0 and no minimum length: only the caps stop it.
  const Shape& s = sphere();
  DrawOptions o;
  o.mode = DrawMode::subdivide;
  o.eps_spacings = 0;
  o.min_length_spacings = 0;
  o.max_depth = 6;
  const DrawnCurve c = draw_curve(*s.context, sphere_arc(3, 60), o);
  EXPECT_TRUE(c.capped);
  EXPECT_EQ(c.points.size(), 2u * 64 + 1);  // every edge halved 6 times
  o.max_depth = 30;
  o.max_nodes = 300;
  const DrawnCurve d = draw_curve(*s.context, sphere_arc(3, 60), o);
  EXPECT_TRUE(d.capped);
  EXPECT_LE(d.points.size(), 300u);
}

TEST(DrawSubdivide, AStraightLineOnAPlaneNeedsOneMidpointPerEdge) {
  // Every midpoint is already on the cloud (step 3): both halves are final at once.
  const Shape& s = plane();
  DesignPolyline d;
  d.vertices = {Vec3d(-0.5, -0.5, 1), Vec3d(0.5, 0.1, 1), Vec3d(0.6, 0.6, 1)};
  d.directions = {Vec3d(0, 0, -1)};
  DrawOptions o;
  o.mode = DrawMode::subdivide;
  const DrawnCurve c = draw_curve(*s.context, d, o);
  EXPECT_EQ(c.points.size(), 5u);
  for (const Vec3d& p : c.points) EXPECT_NEAR(p.z(), 0.0, 1e-6);
}

// ------------------------------------------------------------------------------------------
// Definition 4 on drawn curves

TEST(DrawSmooth, GammaZeroEqualsTheProjectionsExactly) {
  const Shape& s = sphere();
  const DesignPolyline d = sphere_arc(5, 140);
  DrawOptions o;
  o.mode = DrawMode::subdivide;
  const DrawnCurve plain = draw_curve(*s.context, d, o);
  o.mode = DrawMode::smooth;
  o.gamma = 0;
  const DrawnCurve smooth = draw_curve(*s.context, d, o);
  EXPECT_EQ(smooth.points, plain.points);
  o.mode = DrawMode::spline;
  const DrawnCurve spline = draw_curve(*s.context, d, o);
  o.mode = DrawMode::smooth_spline;
  const DrawnCurve smooth_spline = draw_curve(*s.context, d, o);
  EXPECT_EQ(smooth_spline.points, spline.points);
}

// A straight design line over the noisy plane, vertical rays, vertices evenly spaced: the spline
// nodes are evenly spaced too, so the shortest chain is the straight segment.
DesignPolyline straight_over_plane() {
  DesignPolyline d;
  for (int i = 0; i <= 6; ++i) d.vertices.emplace_back(-0.6 + 0.2 * i, -0.3 + 0.1 * i, 0.5);
  d.directions = {Vec3d(0, 0, -1)};
  return d;
}

TEST(DrawSmooth, GammaOneOnAPlaneGivesTheStraightSegment) {
  const Shape& s = noisy_plane();
  DrawOptions o;
  o.mode = DrawMode::smooth_spline;
  o.gamma = 1;
  o.fix_vertices = false;
  o.design_near_cloud = false;  // keep the evenly spaced vertices (moved, they follow the noise)
  const DrawnCurve c = draw_curve(*s.context, straight_over_plane(), o);
  expect_well_formed(c);
  ASSERT_GT(c.points.size(), 20u);
  const Vec3d a = c.points.front(), b = c.points.back();
  // Straight up to the rounding of the spline modes' node rays (about 1/256 spacing, draw_curve.cpp).
  for (const Vec3d& p : c.points) EXPECT_LT((p - a).cross(b - a).norm() / (b - a).norm(), 5e-3 * s.spacing());
  // The ends are their own projections.
  EXPECT_EQ(c.offsets.front(), 0.0);
  EXPECT_EQ(c.offsets.back(), 0.0);
}

TEST(DrawSmooth, LengthShrinksMonotonicallyWithGamma) {
  for (const Shape* s : {&noisy_plane(), &sphere()}) {
    const bool on_plane = s == &noisy_plane();
    DesignPolyline d = on_plane ? straight_over_plane() : sphere_arc(5, 140);
    DrawOptions o;
    o.mode = DrawMode::smooth;
    o.min_length_spacings = 1;  // many nodes, visible wrinkles on the noisy plane
    double prev_len = std::numeric_limits<double>::infinity(), prev_len2 = prev_len;
    double first = 0, last = 0;
    for (int i = 0; i <= 10; ++i) {
      o.gamma = i / 10.0;
      const DrawnCurve c = draw_curve(*s->context, d, o);
      expect_well_formed(c);
      const double len = length(c.points), len2 = length2(c.points);
      if (i == 0) first = len;
      if (i == 10) last = len;
      // The squared length L is non-increasing in g (minimisers of (1-g) P + g L); the plain length
      // follows it here.
      EXPECT_LE(len2, prev_len2 * (1 + 1e-12)) << "gamma " << o.gamma;
      EXPECT_LE(len, prev_len * (1 + 1e-12)) << "gamma " << o.gamma;
      prev_len = len;
      prev_len2 = len2;
    }
    EXPECT_LT(last, first);
    o.gamma = 0.5;
    const double mid = length(draw_curve(*s->context, d, o).points);
    EXPECT_LT(mid, first);
    EXPECT_GT(mid, last);
  }
}

TEST(DrawSmooth, DesignVerticesStayAtTheirProjections) {
  const Shape& s = sphere();
  const DesignPolyline d = sphere_arc(5, 140);
  DrawOptions o;
  o.mode = DrawMode::smooth;
  o.gamma = 0.9;
  const DrawnCurve c = draw_curve(*s.context, d, o);
  for (std::size_t i = 0; i < d.vertices.size(); ++i) {
    const std::size_t k = c.vertex_nodes[i];
    ASSERT_NE(k, DrawnCurve::npos);
    EXPECT_EQ(c.offsets[k], 0.0);
    // (up to the rounding of normalising the direction twice)
    EXPECT_LT((c.points[k] - project_point(*s.context, {d.vertices[i], d.directions[i]}, o.projection).point).norm(),
              1e-12);
  }
}

// ------------------------------------------------------------------------------------------
// Definitions 5 and 6

TEST(DrawSpline, DigitalCurveLiesOnTheSphere) {
  const Shape& s = sphere();
  const DesignPolyline d = sphere_arc(6, 200, Vec3d(1, 0.2, -0.4), Vec3d(0.1, 1, 0.8));
  DrawOptions o;
  o.mode = DrawMode::spline;
  o.design_near_cloud = false;  // the design spline through the vertices as given
  const DrawnCurve c = draw_curve(*s.context, d, o);
  expect_well_formed(c);
  EXPECT_EQ(c.status, CurveStatus::complete);
  // Nodes no farther apart than max_segment_spacings in design space (radius 2), so about half
  // that on the sphere.
  for (std::size_t k = 1; k < c.points.size(); ++k)
    EXPECT_LT((c.points[k] - c.points[k - 1]).norm(), 0.6 * o.max_segment_spacings * s.spacing());
  for (const Vec3d& p : c.points) EXPECT_NEAR(p.norm(), 1.0, 0.05 * s.spacing());
  // The design spline interpolates the design; the exporters' spline interpolates the points.
  const std::vector<double> params = chord_length_parameters(d.vertices);
  for (std::size_t i = 0; i < d.vertices.size(); ++i)
    EXPECT_LT((evaluate(c.design_spline, params[i]) - d.vertices[i]).norm(), 1e-10);
  ASSERT_FALSE(c.spline.empty());
  EXPECT_EQ(c.spline.degree, 3);
  const std::vector<double> up = chord_length_parameters(c.points);
  for (std::size_t k = 0; k < c.points.size(); ++k) EXPECT_LT((evaluate(c.spline, up[k]) - c.points[k]).norm(), 1e-9);
  ASSERT_FALSE(c.design_directions.empty());
  EXPECT_LT((evaluate_direction(c.design_directions, 0) - d.directions[0].normalized()).norm(), 1e-12);
}

TEST(DrawSpline, SmoothDigitalCurveStaysCloseToTheSphere) {
  const Shape& s = sphere();
  const DesignPolyline d = sphere_arc(6, 200, Vec3d(1, 0.2, -0.4), Vec3d(0.1, 1, 0.8));
  DrawOptions o;
  o.mode = DrawMode::smooth_spline;
  const DrawnCurve c = draw_curve(*s.context, d, o);
  expect_well_formed(c);
  // Smoothing pulls the nodes inside the sphere. Moving K nodes in by d shortens each of the K
  // segments (length h) by about h d / R, so (1-g) d^2 against g 2 h^2 d / R per node balance at
  // d = g / (1 - g) h^2 / R: the shrinkage grows with the node spacing h.
  double h = 0;
  for (std::size_t k = 1; k < c.points.size(); ++k) h = std::max(h, (c.points[k] - c.points[k - 1]).norm());
  const double g = o.gamma, bound = g / (1 - g) * h * h / 1.0;
  double deepest = 0;
  for (const Vec3d& p : c.points) {
    EXPECT_NEAR(p.norm(), 1.0, bound + 0.05 * s.spacing());
    deepest = std::max(deepest, 1 - p.norm());
  }
  EXPECT_GT(deepest, 0.2 * bound);  // and it does pull
  EXPECT_LT(length2(c.points), length2(draw_curve(*s.context, d, [&] {
                                          DrawOptions p = o;
                                          p.mode = DrawMode::spline;
                                          return p;
                                        }()).points));
  const std::vector<double> up = chord_length_parameters(c.points);
  for (std::size_t k = 0; k < c.points.size(); ++k) EXPECT_LT((evaluate(c.spline, up[k]) - c.points[k]).norm(), 1e-9);
}

TEST(DrawSpline, TwoVerticesOnACylinderFollowTheSurface) {
  // The design spline is a straight line (degree 1); the node spacing limit makes its projection
  // wrap around the cylinder instead of cutting through it.
  const Shape& s = cylinder();
  DesignPolyline d;
  d.vertices = {Vec3d(2, -0.9, 0), Vec3d(2, 0.9, 0.5)};
  d.directions = {Vec3d(-1, 0, 0)};
  for (bool near : {false, true}) {
    SCOPED_TRACE(near ? "design near the cloud" : "design as given");
    DrawOptions o;
    o.mode = DrawMode::spline;
    o.design_near_cloud = near;
    const DrawnCurve c = draw_curve(*s.context, d, o);
    expect_well_formed(c);
    EXPECT_EQ(c.status, CurveStatus::complete);
    EXPECT_EQ(c.design_spline.degree, 1);
    EXPECT_TRUE(c.design_directions.empty());
    for (const Vec3d& p : c.points) {
      EXPECT_NEAR(p.head<2>().norm(), 1.0, 0.05 * s.spacing());
      EXPECT_GT(p.x(), 0);  // the front of the cylinder, never its back
    }
    EXPECT_GT(c.points.size(), 12u);  // a 1.8 long arc, nodes at most 10 spacings (0.14) apart
  }
}

TEST(DrawSpline, PerspectiveClicksOnTheNearPlaneStillGiveDenseNodes) {
  // A camera at (0, 0, 5) looking at the unit sphere: the clicks' vertices lie on its near plane,
  // 0.01 from the eye, so the design spline is about 500 times smaller than the curve on the
  // sphere. design_near_cloud moves it to the sphere's scale, where the node spacing limit holds.
  const Shape& s = sphere();
  const Vec3d eye(0, 0, 5);
  DesignPolyline d;
  for (const Vec3d& target : {Vec3d(-0.75, 0.1, 0.6), Vec3d(0.1, -0.2, 0.9), Vec3d(0.75, 0.1, 0.6)}) {
    const Vec3d dir = (target - eye).normalized();
    d.vertices.push_back(eye + 0.01 * dir);
    d.directions.push_back(dir);
  }
  DrawOptions o;
  o.mode = DrawMode::smooth_spline;
  const DrawnCurve c = draw_curve(*s.context, d, o);
  expect_well_formed(c);
  EXPECT_EQ(c.status, CurveStatus::complete);
  for (std::size_t k = 1; k < c.points.size(); ++k)
    EXPECT_LT((c.points[k] - c.points[k - 1]).norm(), 1.5 * o.max_segment_spacings * s.spacing()) << k;
  for (const Vec3d& p : c.points) EXPECT_GT(p.z(), 0);  // the side facing the camera
  // The design spline passes standoff_spacings in front of each click's projection.
  const std::vector<double> params = chord_length_parameters(
      [&] {
        std::vector<Vec3d> v;
        for (std::size_t i = 0; i < d.vertices.size(); ++i) {
          const Vec3d hit = project_point(*s.context, {d.vertices[i], d.directions[i]}, o.projection).point;
          v.push_back(hit - o.standoff_spacings * s.spacing() * d.directions[i]);
        }
        return v;
      }());
  for (std::size_t i = 0; i < d.vertices.size(); ++i) {
    const Vec3d hit = project_point(*s.context, {d.vertices[i], d.directions[i]}, o.projection).point;
    EXPECT_LT((evaluate(c.design_spline, params[i]) - (hit - o.standoff_spacings * s.spacing() * d.directions[i])).norm(),
              1e-6);
  }
  // As given, the tiny design spline gets only its initial pieces: 4 per vertex interval.
  o.design_near_cloud = false;
  const DrawnCurve sparse = draw_curve(*s.context, d, o);
  EXPECT_EQ(sparse.points.size(), 9u);
  EXPECT_GT(c.points.size(), 2 * sparse.points.size());
}

// ------------------------------------------------------------------------------------------
// Misses

TEST(DrawMiss, VerticesOffTheCloudAreDroppedAndReported) {
  const Shape& s = plane();
  DesignPolyline d;
  d.vertices = {Vec3d(-0.8, 0, 1), Vec3d(-0.2, 0, 1), Vec3d(3, 0, 1), Vec3d(0.5, 0.3, 1)};  // [2] off the patch
  d.directions = {Vec3d(0, 0, -1)};
  for (DrawMode mode : {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    const DrawnCurve c = draw_curve(*s.context, d, o);
    expect_well_formed(c);
    EXPECT_EQ(c.status, CurveStatus::partial);
    EXPECT_EQ(c.missed, 1u);
    EXPECT_EQ(c.vertex_nodes[2], DrawnCurve::npos);
    ASSERT_NE(c.vertex_nodes[1], DrawnCurve::npos);
    ASSERT_NE(c.vertex_nodes[3], DrawnCurve::npos);
    // The edge from vertex 1 to vertex 3 lies over the patch: sampled anew, no gap.
    EXPECT_TRUE(c.gaps.empty());
    EXPECT_GT(c.vertex_nodes[3], c.vertex_nodes[1] + 1);
    for (const Vec3d& p : c.points) EXPECT_LT(std::abs(p.x()), 1.0);
  }
  // The spline modes follow the design spline out to vertex 2, off the patch: a gap.
  for (DrawMode mode : {DrawMode::spline, DrawMode::smooth_spline}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    const DrawnCurve c = draw_curve(*s.context, d, o);
    expect_well_formed(c);
    EXPECT_EQ(c.status, CurveStatus::partial);
    EXPECT_GT(c.missed, 1u);
    EXPECT_EQ(c.vertex_nodes[2], DrawnCurve::npos);
    ASSERT_EQ(c.gaps.size(), 1u);
    EXPECT_GT(c.gaps[0], c.vertex_nodes[1]);
    EXPECT_LE(c.gaps[0], c.vertex_nodes[3]);
  }
}

TEST(DrawMiss, AHoleLeavesAGapInEveryMode) {
  const Shape& s = holed_plane();
  DesignPolyline d;
  d.vertices = {Vec3d(-0.8, 0.02, 1), Vec3d(0.0, -0.02, 1), Vec3d(0.8, 0.03, 1)};  // [1] over the hole
  d.directions = {Vec3d(0, 0, -1)};
  for (DrawMode mode : {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                        DrawMode::smooth_spline}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    const DrawnCurve c = draw_curve(*s.context, d, o);
    expect_well_formed(c);
    EXPECT_EQ(c.status, CurveStatus::partial);
    EXPECT_GE(c.missed, 1u);
    ASSERT_EQ(c.gaps.size(), 1u);
    // No node inside the hole; the gap's chord crosses it.
    for (const Vec3d& p : c.points) EXPECT_GT(p.head<2>().norm(), 0.25);
    const std::size_t g = c.gaps[0];
    EXPECT_LT(c.points[g - 1].x(), 0);
    EXPECT_GT(c.points[g].x(), 0);
  }
}

TEST(DrawMiss, ACurveOffTheCloudFailsWithoutAnError) {
  const Shape& s = plane();
  DesignPolyline d;
  d.vertices = {Vec3d(5, 5, 1), Vec3d(6, 5, 1), Vec3d(6, 6, 1)};
  d.directions = {Vec3d(0, 0, -1)};
  for (DrawMode mode : {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                        DrawMode::smooth_spline}) {
    DrawOptions o;
    o.mode = mode;
    const DrawnCurve c = draw_curve(*s.context, d, o);
    EXPECT_EQ(c.status, CurveStatus::failed) << to_string(mode);
    EXPECT_TRUE(c.points.empty());
    EXPECT_GE(c.missed, 3u);
    EXPECT_EQ(c.vertex_nodes, std::vector<std::size_t>(3, DrawnCurve::npos));
  }
}

// ------------------------------------------------------------------------------------------
// Bad input

TEST(DrawErrors, BadDesignsAndOptionsThrowNamingTheArgument) {
  const ProjectionContext& ctx = *plane().context;
  const auto err = [&](DesignPolyline d, DrawOptions o = {}) { return error_of([&] { draw_curve(ctx, d, o); }); };
  DesignPolyline good;
  good.vertices = {Vec3d(0, 0, 1), Vec3d(0.5, 0, 1), Vec3d(0.5, 0.5, 1)};
  good.directions = {Vec3d(0, 0, -1)};
  EXPECT_NO_THROW(draw_curve(ctx, good));

  DesignPolyline d = good;
  d.vertices.resize(1);
  EXPECT_NE(err(d).find("draw_curve: design has 1 vertices, needs at least 2"), std::string::npos);
  d = good;
  d.vertices[2] = d.vertices[1];
  EXPECT_NE(err(d).find("design.vertices[2]=(0.5, 0, 1) repeats design.vertices[1]"), std::string::npos);
  d = good;
  d.vertices[1].y() = kNaN;
  EXPECT_NE(err(d).find("design.vertices[1]=(0.5, nan, 1) is not finite"), std::string::npos);
  d = good;
  d.directions = {Vec3d(0, 0, -1), Vec3d::Zero(), Vec3d(0, 0, -1)};
  EXPECT_NE(err(d).find("design.directions[1]=(0, 0, 0) is zero or not finite"), std::string::npos);
  d.directions[1] = Vec3d(0, kNaN, -1);
  EXPECT_NE(err(d).find("design.directions[1]"), std::string::npos);
  d.directions = {Vec3d(0, 0, -1), Vec3d(0, 0, -1)};
  EXPECT_NE(err(d).find("2 directions for 3 vertices"), std::string::npos);
  d.directions = {Vec3d(0, 0, -1), Vec3d(0.01, 0, 1), Vec3d(0, 0, -1)};
  EXPECT_NE(err(d).find("design.directions[1] and design.directions[0] are more than 170 degrees"),
            std::string::npos);

  DrawOptions o;
  o.gamma = 1.5;
  EXPECT_NE(err(good, o).find("options.gamma=1.5 must be in [0, 1]"), std::string::npos);
  o.gamma = kNaN;
  EXPECT_NE(err(good, o).find("options.gamma=nan"), std::string::npos);
  o = {};
  o.gamma = -0.01;
  EXPECT_NE(err(good, o).find("options.gamma=-0.01"), std::string::npos);
  o = {};
  o.samples_per_segment = 0;
  EXPECT_NE(err(good, o).find("options.samples_per_segment=0"), std::string::npos);
  o = {};
  o.degree = 0;
  EXPECT_NE(err(good, o).find("options.degree=0"), std::string::npos);
  o = {};
  o.chord_tolerance_spacings = kNaN;
  EXPECT_NE(err(good, o).find("options.chord_tolerance_spacings"), std::string::npos);
  o = {};
  o.eps_spacings = -1;
  EXPECT_NE(err(good, o).find("options.eps_spacings=-1"), std::string::npos);
  o = {};
  o.projection.eps = -1;
  EXPECT_NE(err(good, o).find("eps"), std::string::npos);
}

TEST(DrawModes, NamesRoundTrip) {
  for (DrawMode m : {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                     DrawMode::smooth_spline})
    EXPECT_EQ(parse_draw_mode(to_string(m)), m);
  EXPECT_NE(error_of([] { parse_draw_mode("bezier"); }).find("unknown mode \"bezier\" (expected explicit, subdivide, smooth, spline or smooth-spline)"), std::string::npos);
  const DesignPolyline d = design_from_rays({{Vec3d(1, 2, 3), Vec3d(0, 0, -1)}, {Vec3d(2, 2, 3), Vec3d(0, 1, -1)}});
  EXPECT_EQ(d.vertices[1], Vec3d(2, 2, 3));
  EXPECT_EQ(d.directions[1], Vec3d(0, 1, -1));
}

}  // namespace
}  // namespace cloudcurves
