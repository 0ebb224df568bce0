// Closed curves (DrawOptions::closed) against ground truth: a loop of design vertices around a
// cylinder gives a curve on the cylinder that returns to its start, whose seam turns like the rest
// of the loop in the spline modes; explicit closed equals the open polyline with its closing edge.
#include <cloudcurves/core/error.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/smooth_projection.h>
#include <cloudcurves/export/curves.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>

#include "support/analytic.h"
#include "support/random_cloud.h"

namespace cloudcurves {
namespace {

struct Cylinder {  // radius 1, z in [-2, 2]
  Cloud cloud;
  std::unique_ptr<ProjectionContext> context;
  Cylinder() {
    sample::SampleOptions o;
    o.points = 30000;
    o.seed = 21;
    cloud = sample::sample_cylinder(1.0, 4.0, o);
    context = std::make_unique<ProjectionContext>(cloud);
  }
};
const Cylinder& cylinder() {
  static const Cylinder c;
  return c;
}

// n vertices on a circle of radius 2 around the axis, pointing at it, heights wavy, so that the
// loop on the cylinder is no plane circle and its seam is not special.
DesignPolyline loop_design(int n) {
  DesignPolyline d;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    d.vertices.emplace_back(2 * std::cos(a), 2 * std::sin(a), 0.3 * std::sin(2 * a + 0.4));
    d.directions.emplace_back(-std::cos(a), -std::sin(a), 0);
  }
  return d;
}

// The angle (radians) between segment k-1..k and k..k+1 of a loop whose last point repeats the
// first; k = 0 is the seam.
double turning(const std::vector<Vec3d>& p, std::size_t k) {
  const std::size_t m = p.size() - 1;  // distinct points
  const Vec3d a = p[k] - p[(k + m - 1) % m], b = p[(k + 1) % m] - p[k];
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Half the gradient of the closed loop's energy with respect to t_k (method.md eq. 17 with the
// loop's wrap-around neighbours): zero at every free node of the minimiser.
double gradient(const std::vector<Ray>& rays, const std::vector<double>& t_star, double g, const SmoothProjection& s,
                std::size_t k) {
  const std::size_t K = rays.size();
  const Vec3d n = rays[k].direction.normalized();
  const Vec3d& q = s.points[k];
  return (1 - g) * (s.t[k] - t_star[k]) + g * ((q - s.points[(k + K - 1) % K]).dot(n) + (q - s.points[(k + 1) % K]).dot(n));
}

TEST(DrawClosed, TheCyclicSmoothProjectionMinimisesTheLoopsEnergy) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::size_t K = 40;
  std::vector<Ray> rays(K);
  std::vector<double> t_star(K);
  for (std::size_t k = 0; k < K; ++k) {  // a wobbly ring of rays pointing roughly inwards
    const double a = 2 * M_PI * k / K;
    rays[k] = {Vec3d(2 * std::cos(a), 2 * std::sin(a), 0.3 * u(rng)),
               Vec3d(-std::cos(a) + 0.2 * u(rng), -std::sin(a) + 0.2 * u(rng), 0.2 * u(rng))};
    t_star[k] = 1 + 0.1 * u(rng);
  }
  for (double g : {0.0, 0.3, 0.9}) {
    SCOPED_TRACE(g);
    const SmoothProjection s = smooth_projection_closed(rays, t_star, g);
    for (std::size_t k = 0; k < K; ++k) EXPECT_NEAR(gradient(rays, t_star, g, s, k), 0, 1e-10) << k;
    // No seam: the loop's nodes renumbered from 13 give the same nodes.
    std::vector<Ray> turned(K);
    std::vector<double> turned_t(K);
    for (std::size_t k = 0; k < K; ++k) {
      turned[k] = rays[(k + 13) % K];
      turned_t[k] = t_star[(k + 13) % K];
    }
    const SmoothProjection r = smooth_projection_closed(turned, turned_t, g);
    for (std::size_t k = 0; k < K; ++k) EXPECT_NEAR(r.t[k], s.t[(k + 13) % K], 1e-10) << k;
  }
  // Fixed nodes keep t*; the free ones, across the seam too, are still optimal.
  std::vector<bool> fixed(K, false);
  fixed[5] = fixed[30] = true;
  const SmoothProjection f = smooth_projection_closed(rays, t_star, 0.7, fixed);
  for (std::size_t k = 0; k < K; ++k) {
    if (fixed[k]) EXPECT_EQ(f.t[k], t_star[k]);
    else EXPECT_NEAR(gradient(rays, t_star, 0.7, f, k), 0, 1e-10) << k;
  }
  EXPECT_THROW(smooth_projection_closed(std::vector<Ray>(rays.begin(), rays.begin() + 2), {1, 1}, 0.5), Error);
}

TEST(DrawClosed, EveryModeReturnsToItsStartOnTheCylinder) {
  const Cylinder& s = cylinder();
  const double spacing = s.context->spacing();
  for (DrawMode mode : {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                        DrawMode::smooth_spline}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    o.closed = true;
    const DrawnCurve c = draw_curve(*s.context, loop_design(8), o);
    ASSERT_EQ(c.status, CurveStatus::complete);
    EXPECT_TRUE(c.closed);
    ASSERT_GT(c.points.size(), 16u);
    EXPECT_EQ(c.points.front(), c.points.back());
    for (std::size_t k = 0; k + 1 < c.points.size(); ++k) EXPECT_NE(c.points[k], c.points[k + 1]) << k;
    const double tolerance = mode == DrawMode::smooth || mode == DrawMode::smooth_spline ? 0.3 : 0.05;
    for (const Vec3d& p : c.points) EXPECT_NEAR(p.head<2>().norm(), 1.0, tolerance * spacing + 0.01);
    // Once round the axis: the polar angle advances by 2 pi in total.
    double swept = 0;
    for (std::size_t k = 1; k < c.points.size(); ++k) {
      const double a0 = std::atan2(c.points[k - 1].y(), c.points[k - 1].x());
      const double a1 = std::atan2(c.points[k].y(), c.points[k].x());
      swept += std::remainder(a1 - a0, 2 * M_PI);
    }
    EXPECT_NEAR(swept, 2 * M_PI, 1e-9);
    for (std::size_t i = 0; i < 8; ++i) EXPECT_NE(c.vertex_nodes[i], DrawnCurve::npos) << i;
    EXPECT_EQ(c.vertex_nodes[0], 0u);
  }
}

TEST(DrawClosed, SplineSeamTurnsLikeTheRestOfTheLoop) {
  const Cylinder& s = cylinder();
  for (DrawMode mode : {DrawMode::spline, DrawMode::smooth_spline}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    o.closed = true;
    const DrawnCurve c = draw_curve(*s.context, loop_design(6), o);
    ASSERT_EQ(c.status, CurveStatus::complete);
    // The turning at the seam against its neighbourhood (the nodes within 3 of it on either side,
    // seam excluded): a kink would turn several times more than its neighbours.
    const std::size_t m = c.points.size() - 1;
    double near_max = 0;
    for (std::size_t d = 1; d <= 3; ++d) near_max = std::max({near_max, turning(c.points, d), turning(c.points, m - d)});
    EXPECT_LT(turning(c.points, 0), 1.5 * near_max + 1e-3) << "seam " << turning(c.points, 0) << " near " << near_max;
    // The same loop drawn open (its first vertex repeated last) has the kink the periodic one
    // avoids: that shows the test can fail.
    DesignPolyline open = loop_design(6);
    open.vertices.push_back(open.vertices.front());
    open.directions.push_back(open.directions.front());
    DrawOptions oo = o;
    oo.closed = false;
    const DrawnCurve k = draw_curve(*s.context, open, oo);
    const std::vector<Vec3d>& q = k.points;
    const Vec3d t_end = (q[q.size() - 1] - q[q.size() - 2]).normalized(), t_start = (q[1] - q[0]).normalized();
    const double open_seam = std::acos(std::clamp(t_end.dot(t_start), -1.0, 1.0));
    EXPECT_GT(open_seam, 2 * turning(c.points, 0));
  }
}

TEST(DrawClosed, ExplicitClosedIsThePolylinePlusItsClosingEdge) {
  const Cylinder& s = cylinder();
  for (DrawMode mode : {DrawMode::explicit_segments, DrawMode::subdivide}) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    o.closed = true;
    const DrawnCurve closed = draw_curve(*s.context, loop_design(5), o);
    DesignPolyline open = loop_design(5);
    open.vertices.push_back(open.vertices.front());
    open.directions.push_back(open.directions.front());
    o.closed = false;
    const DrawnCurve reference = draw_curve(*s.context, open, o);
    EXPECT_EQ(closed.points, reference.points);
  }
}

TEST(DrawClosed, SmoothClosedAtGammaZeroIsTheProjections) {
  // g = 0: the smooth projection keeps every node at its projection, closed or not, so the smooth
  // loop equals the subdivided one.
  const Cylinder& s = cylinder();
  DrawOptions o;
  o.closed = true;
  o.mode = DrawMode::subdivide;
  const DrawnCurve plain = draw_curve(*s.context, loop_design(7), o);
  o.mode = DrawMode::smooth;
  o.gamma = 0;
  o.fix_vertices = false;
  const DrawnCurve smooth = draw_curve(*s.context, loop_design(7), o);
  ASSERT_EQ(plain.points.size(), smooth.points.size());
  for (std::size_t k = 0; k < plain.points.size(); ++k) EXPECT_LT((plain.points[k] - smooth.points[k]).norm(), 1e-12) << k;
  // g > 0 shortens the loop (eq. 17 trades closeness for length) and keeps it closed.
  o.gamma = 0.8;
  const DrawnCurve tight = draw_curve(*s.context, loop_design(7), o);
  double l0 = 0, l1 = 0;
  for (std::size_t k = 1; k < plain.points.size(); ++k) l0 += (plain.points[k] - plain.points[k - 1]).norm();
  for (std::size_t k = 1; k < tight.points.size(); ++k) l1 += (tight.points[k] - tight.points[k - 1]).norm();
  EXPECT_LT(l1, l0);
  EXPECT_EQ(tight.points.front(), tight.points.back());
}

TEST(DrawClosed, BadClosedDesignsThrow) {
  const Cylinder& s = cylinder();
  DrawOptions o;
  o.closed = true;
  DesignPolyline two = loop_design(2);
  EXPECT_THROW(draw_curve(*s.context, two, o), Error);
  DesignPolyline repeated = loop_design(4);
  repeated.vertices.push_back(repeated.vertices.front());
  repeated.directions.push_back(repeated.directions.front());
  try {
    draw_curve(*s.context, repeated, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("design.vertices[4] repeats design.vertices[0]"), std::string::npos) << e.what();
  }
}

TEST(DrawClosed, ExportsAreClosed) {
  const Cylinder& s = cylinder();
  DrawOptions o;
  o.mode = DrawMode::explicit_segments;
  o.samples_per_segment = 2;
  o.closed = true;
  const ExportedCurve c = exported_curve(draw_curve(*s.context, loop_design(4), o), Vec3d::Zero(), "loop");
  ASSERT_TRUE(c.closed);
  const std::size_t m = c.points.size() - 1;  // distinct points
  auto text = [&](const char* name) {
    std::ostringstream out;
    write_curves(out, name, {c});
    return out.str();
  };
  const std::string obj = text("c.obj");
  std::string l_record = "l";
  for (std::size_t i = 1; i <= m; ++i) l_record += " " + std::to_string(i);
  l_record += " 1\n";
  EXPECT_NE(obj.find(l_record), std::string::npos) << obj;
  EXPECT_EQ(occurrences(obj, "\nv "), m);  // the copy of the first point is not written
  EXPECT_NE(text("c.json").find("\"closed\": true"), std::string::npos);
  EXPECT_NE(text("c.svg").find("<polygon"), std::string::npos);
  const std::string dxf = text("c.dxf");
  EXPECT_NE(dxf.find("70\n9\n"), std::string::npos);
  EXPECT_EQ(occurrences(dxf, "VERTEX\n"), m);
}

}  // namespace
}  // namespace cloudcurves
