// IncrementalDrawer (draw/incremental_draw.h): after random move, insert and delete sequences in
// every mode a redraw equals draw_curve bit for bit, reuses the projections away from the edit,
// never reuses one made with other projection options, and keeps the redraw that began last.
#include <cloudcurves/core/error.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/incremental_draw.h>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "support/analytic.h"
#include "support/random_cloud.h"

namespace cloudcurves {
namespace {

struct Shape {
  Cloud cloud;
  std::unique_ptr<ProjectionContext> context;
  explicit Shape(Cloud c) : cloud(std::move(c)), context(std::make_unique<ProjectionContext>(cloud)) {}
};

sample::SampleOptions points(std::size_t n, std::uint64_t seed, double noise = 0) {
  sample::SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.noise = noise;
  return o;
}

const Shape& cylinder() {  // radius 1, z in [-2, 2], a little noise
  static const Shape s(sample::sample_cylinder(1.0, 4.0, points(30000, 21, 0.003)));
  return s;
}
const Shape& holed_plane() {  // z = 0, [-1, 1]^2 without the disc |(x, y)| < 0.3
  static const Shape s([] {
    const Cloud full = sample::sample_plane(2.0, 2.0, points(20000, 22));
    Cloud c;
    for (const Vec3f& p : full.points)
      if (p.head<2>().norm() >= 0.3f) c.points.push_back(p);
    return c;
  }());
  return s;
}

const DrawMode kModes[] = {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                           DrawMode::smooth_spline};

// A helix around the cylinder, each vertex 2 from the axis and pointing at it, as a camera would.
DesignPolyline helix(int vertices) {
  DesignPolyline d;
  for (int i = 0; i < vertices; ++i) {
    const double a = 3.0 * i / (vertices - 1), z = -1.5 + 3.0 * i / (vertices - 1) + 0.2 * std::sin(4 * a);
    d.vertices.emplace_back(2 * std::cos(a), 2 * std::sin(a), z);
    d.directions.emplace_back(-std::cos(a), -std::sin(a), 0.1 * std::sin(a));
  }
  return d;
}

void expect_same_spline(const BSplineCurve& a, const BSplineCurve& b) {
  EXPECT_EQ(a.degree, b.degree);
  EXPECT_EQ(a.knots, b.knots);
  EXPECT_EQ(a.control, b.control);
}

// Every member, exactly.
void expect_same(const DrawnCurve& a, const DrawnCurve& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.directions, b.directions);
  EXPECT_EQ(a.node_status, b.node_status);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.vertex_nodes, b.vertex_nodes);
  EXPECT_EQ(a.gaps, b.gaps);
  EXPECT_EQ(a.missed, b.missed);
  EXPECT_EQ(a.capped, b.capped);
  expect_same_spline(a.design_spline, b.design_spline);
  expect_same_spline(a.design_directions, b.design_directions);
  expect_same_spline(a.spline, b.spline);
}

// One random edit of the design: move a vertex (origin and direction), insert one between two,
// or delete one (keeping at least 3).
void edit(DesignPolyline& d, test::Rng& rng, double step) {
  const std::size_t n = d.vertices.size();
  const double what = rng.uniform();
  if (what < 0.6 || n < 4) {
    const auto i = static_cast<std::size_t>(rng.uniform() * n);
    d.vertices[i] += step * Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    d.directions[i] += 0.02 * Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  } else if (what < 0.8) {
    const auto i = static_cast<std::size_t>(rng.uniform() * (n - 1));
    d.vertices.insert(d.vertices.begin() + i + 1, 0.5 * (d.vertices[i] + d.vertices[i + 1]) +
                                                     0.3 * step * Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), 0));
    d.directions.insert(d.directions.begin() + i + 1, 0.5 * (d.directions[i] + d.directions[i + 1]));
  } else {
    const auto i = static_cast<std::size_t>(rng.uniform() * n);
    d.vertices.erase(d.vertices.begin() + i);
    d.directions.erase(d.directions.begin() + i);
  }
}

void random_edits_equal_full_draws(const Shape& s, DesignPolyline d, DrawMode mode, std::uint64_t seed,
                                   double step) {
  DrawOptions o;
  o.mode = mode;
  IncrementalDrawer drawer(*s.context);
  test::Rng rng(seed);
  std::size_t reused = 0;
  for (int round = 0; round < 12; ++round) {
    SCOPED_TRACE(testing::Message() << to_string(mode) << " seed " << seed << " round " << round);
    RedrawStats stats;
    const DrawnCurve incremental = drawer.draw(d, o, &stats);
    expect_same(incremental, draw_curve(*s.context, d, o));
    if (round > 0) reused += stats.reused;
    edit(d, rng, step);
  }
  EXPECT_GT(reused, 0u) << to_string(mode) << ": no projection was ever kept";
}

TEST(IncrementalDraw, RandomEditsEqualFullDrawsInEveryMode) {
  for (const DrawMode mode : kModes)
    for (const std::uint64_t seed : {1, 2}) random_edits_equal_full_draws(cylinder(), helix(14), mode, seed, 0.05);
}

// Over a hole: nodes that miss, gaps and dropped vertices are redrawn the same too.
TEST(IncrementalDraw, RandomEditsOverAHoleEqualFullDraws) {
  DesignPolyline d;
  for (int i = 0; i < 9; ++i) {
    d.vertices.emplace_back(-0.9 + 1.8 * i / 8, 0.1 * std::sin(3.0 * i), 1.0);
    d.directions.emplace_back(0, 0, -1);
  }
  for (const DrawMode mode : kModes) random_edits_equal_full_draws(holed_plane(), d, mode, 3, 0.1);
}

// Explicit segments: moving an inner vertex changes exactly its own ray and the samples of its
// two edges, and only those are projected again.
TEST(IncrementalDraw, ExplicitMoveProjectsOnlyTheTwoEdges) {
  const Shape& s = cylinder();
  DesignPolyline d = helix(10);
  DrawOptions o;
  o.mode = DrawMode::explicit_segments;
  IncrementalDrawer drawer(*s.context);
  RedrawStats first;
  drawer.draw(d, o, &first);
  const std::size_t rays = 10 + 9 * static_cast<std::size_t>(o.samples_per_segment - 1);
  EXPECT_EQ(first.projected, rays);
  d.vertices[4] += Vec3d(0, 0, 0.03);
  RedrawStats moved;
  expect_same(drawer.draw(d, o, &moved), draw_curve(*s.context, d, o));
  EXPECT_EQ(moved.projected, 1 + 2 * static_cast<std::size_t>(o.samples_per_segment - 1));
  EXPECT_EQ(moved.projected + moved.reused, rays);
}

// The spline modes change everywhere when a vertex moves, by less and less away from it; the
// nodes' rays are rounded so that the far ones repeat exactly. On a long curve most are reused.
TEST(IncrementalDraw, SplineMoveProjectsAroundTheMove) {
  const Shape& s = cylinder();
  DesignPolyline d = helix(40);
  for (const DrawMode mode : {DrawMode::spline, DrawMode::smooth_spline}) {
    DrawOptions o;
    o.mode = mode;
    IncrementalDrawer drawer(*s.context);
    RedrawStats first;
    drawer.draw(d, o, &first);
    DesignPolyline moved = d;
    moved.vertices[20] += Vec3d(0, 0, 3 * s.context->spacing());
    RedrawStats again;
    expect_same(drawer.draw(moved, o, &again), draw_curve(*s.context, moved, o));
    EXPECT_LT(again.projected, first.projected / 2) << to_string(mode);
    EXPECT_GT(again.projected, 0u) << to_string(mode);
  }
}

// A kept projection is never used with other projection options: the same design redrawn with
// another method, miss distance or fit projects exactly what a fresh drawer does, equals the full
// draw, and going back projects everything again (only the latest options' projections are kept).
TEST(IncrementalDraw, OtherProjectionOptionsReuseNothing) {
  const Shape& s = cylinder();
  const DesignPolyline d = helix(8);
  const auto fresh_stats = [&](const DrawOptions& o) {
    IncrementalDrawer fresh(*s.context);
    RedrawStats stats;
    fresh.draw(d, o, &stats);
    return stats;
  };
  for (const DrawMode mode : kModes) {
    SCOPED_TRACE(to_string(mode));
    DrawOptions o;
    o.mode = mode;
    IncrementalDrawer drawer(*s.context);
    drawer.draw(d, o);
    RedrawStats same;
    drawer.draw(d, o, &same);
    EXPECT_EQ(same.projected, 0u);
    for (const auto change : {+[](DrawOptions& x) { x.projection.method = ProjectionMethod::paper; },
                              +[](DrawOptions& x) { x.projection.miss_spacings = 3; },
                              +[](DrawOptions& x) { x.projection.fit.neighbours = 20; }}) {
      DrawOptions other = o;
      change(other);
      RedrawStats stats;
      expect_same(drawer.draw(d, other, &stats), draw_curve(*s.context, d, other));
      const RedrawStats fresh = fresh_stats(other);
      EXPECT_EQ(stats.projected, fresh.projected);
      EXPECT_EQ(stats.reused, fresh.reused);
      RedrawStats back;
      expect_same(drawer.draw(d, o, &back), draw_curve(*s.context, d, o));
      EXPECT_EQ(back.projected, fresh_stats(o).projected);
    }
  }
}

// Draw options other than the projection's are applied whole on every redraw: a change of the
// node spacing or gamma gives draw_curve's answer for the new options.
TEST(IncrementalDraw, OtherDrawOptionsEqualFullDraws) {
  const Shape& s = cylinder();
  const DesignPolyline d = helix(8);
  IncrementalDrawer drawer(*s.context);
  for (const DrawMode mode : kModes) {
    DrawOptions o;
    o.mode = mode;
    expect_same(drawer.draw(d, o), draw_curve(*s.context, d, o));
    o.gamma = 0.9;
    o.samples_per_segment = 7;
    o.min_length_spacings = 4;
    o.max_segment_spacings = 4;
    o.fix_vertices = false;
    expect_same(drawer.draw(d, o), draw_curve(*s.context, d, o));
  }
}

// Of two overlapping redraws the one that began last is kept, whatever order they finish in.
TEST(IncrementalDraw, TheRedrawThatBeganLastIsKept) {
  const Shape& s = cylinder();
  DrawOptions o;
  o.mode = DrawMode::explicit_segments;
  const DesignPolyline a = helix(6), b = helix(9);
  IncrementalDrawer drawer(*s.context);
  IncrementalDrawer::Redraw first = drawer.begin(), second = drawer.begin();
  second.draw(b, o);
  first.draw(a, o);
  drawer.keep(std::move(second));
  drawer.keep(std::move(first));  // began earlier: not kept
  RedrawStats stats;
  drawer.draw(b, o, &stats);
  EXPECT_EQ(stats.projected, 0u);
}

// Redraws of one drawer from several threads at once: each equals its full draw.
TEST(IncrementalDraw, ConcurrentRedrawsEqualFullDraws) {
  const Shape& s = cylinder();
  IncrementalDrawer drawer(*s.context);
  std::vector<DesignPolyline> designs;
  for (int t = 0; t < 4; ++t) {
    DesignPolyline d = helix(12);
    d.vertices[5] += Vec3d(0, 0, 0.02 * t);
    designs.push_back(d);
  }
  DrawOptions o;
  o.mode = DrawMode::smooth_spline;
  std::vector<DrawnCurve> got(designs.size() * 3);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < designs.size(); ++t)
    threads.emplace_back([&, t] {
      for (int r = 0; r < 3; ++r) got[t * 3 + r] = drawer.draw(designs[(t + r) % designs.size()], o);
    });
  for (std::thread& t : threads) t.join();
  for (std::size_t t = 0; t < designs.size(); ++t)
    for (int r = 0; r < 3; ++r) expect_same(got[t * 3 + r], draw_curve(*s.context, designs[(t + r) % designs.size()], o));
}

// Errors are draw_curve's, and a failed redraw leaves the drawer usable.
TEST(IncrementalDraw, BadInputThrowsAsDrawCurve) {
  const Shape& s = cylinder();
  IncrementalDrawer drawer(*s.context);
  DesignPolyline d = helix(5);
  d.directions[2] = Vec3d::Zero();
  EXPECT_THROW(drawer.draw(d, {}), Error);
  DrawOptions bad;
  bad.projection.eps = -1;
  EXPECT_THROW(drawer.draw(helix(5), bad), Error);
  expect_same(drawer.draw(helix(5), {}), draw_curve(*s.context, helix(5), {}));
  EXPECT_THROW(drawer.draw(helix(5), bad), Error);  // kept projections do not hide the bad options
  // A bad ray after kept ones: project_points' error, naming its index in the whole batch.
  const std::vector<Ray> good = {{Vec3d(2, 0, 0), Vec3d(-1, 0, 0)}};
  IncrementalDrawer::Redraw first = drawer.begin();
  first.project(good, {});
  drawer.keep(std::move(first));
  const std::vector<Ray> rays = {good[0], {Vec3d(2, 0, 0), Vec3d::Zero()}};
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  IncrementalDrawer::Redraw second = drawer.begin();
  EXPECT_EQ(message([&] { second.project(rays, {}); }), message([&] { project_points(*s.context, rays, {}); }));
  EXPECT_NE(message([&] { project_points(*s.context, rays, {}); }).find("rays[1]"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
