// Normal orientation (estimate/orientation.h, method.md B.1): propagation plus one flip per component
// on closed shapes (outward), thin shapes and the stone tool (against exact normals), open
// patches (consistent), several components, the input-normal and viewpoint rules.
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/orientation.h>
#include "support/analytic.h"
#include <cloudcurves/sample/stone_tool.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "estimate/visibility_vote.h"
#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::sampled;

// PCA normals (unoriented, as the solver leaves them) and the angle-criterion graph.
struct Unoriented {
  Indexed shape;
  std::vector<Vec3f> normals;
  KeptNeighbours graph;
  explicit Unoriented(Cloud c) : shape(std::move(c)) {
    const NeighbourIndices nb = find_neighbours(*shape.tree, 30);
    normals = estimate_normals(shape.cloud.points, nb);
    graph = select_neighbours(shape.cloud.points, normals, nb, 35);
  }
  const std::vector<Vec3f>& points() const { return shape.cloud.points; }
};

// Points whose oriented normal disagrees with `outward` (a direction, need not be unit).
std::size_t wrong(const Unoriented&, const std::vector<Vec3f>& normals, const std::function<Vec3f(std::size_t)>& outward) {
  std::size_t bad = 0;
  for (std::size_t i = 0; i < normals.size(); ++i) bad += normals[i].dot(outward(i)) <= 0;
  return bad;
}

TEST(Orientation, ClosedSphereAndEllipsoidPointOutward) {
  const Unoriented s(sample::sample_sphere(1, sampled(20000, 3)));
  std::size_t inward = 0;
  for (std::size_t i = 0; i < s.normals.size(); ++i) inward += s.normals[i].dot(s.points()[i]) < 0;
  EXPECT_GT(inward, 1000u);  // the solver's signs are arbitrary: there is something to do
  std::vector<Vec3f> n = s.normals;
  const OrientationReport r = orient_normals(s.points(), n, s.graph);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.ambiguous_components, 0u);
  EXPECT_EQ(wrong(s, n, [&](std::size_t i) { return s.points()[i]; }), 0u);

  Cloud e = sample::sample_sphere(1, sampled(30000, 4));
  const Vec3f axes(3, 1, 0.3f);
  for (Vec3f& p : e.points) p = p.cwiseProduct(axes);
  const Unoriented el(std::move(e));
  n = el.normals;
  orient_normals(el.points(), n, el.graph);
  const Vec3f inv2 = axes.cwiseProduct(axes).cwiseInverse();
  EXPECT_EQ(wrong(el, n, [&](std::size_t i) { return el.points()[i].cwiseProduct(inv2); }), 0u);
}

TEST(Orientation, EachVoterTellsItsOwnSide) {
  // A region whose normals are not consistent (here: a sphere whose lower half points in) gets
  // no clear vote, but each of its voters tells its own side; orient_normals then seeds the
  // region from them (the rotor of RealMeshes: a region that ran round a thin wall's rim).
  const Indexed s(sample::sample_sphere(1, sampled(20000, 3)));
  std::vector<Vec3f> normals(s.cloud.size());
  std::vector<std::uint32_t> members;
  for (std::uint32_t i = 0; i < s.cloud.size(); ++i) {
    const Vec3f& p = s.cloud.points[i];
    normals[i] = p.z() >= 0 ? p.normalized() : Vec3f(-p.normalized());
    members.push_back(i);
  }
  estimate_detail::RayField field;
  field.tree = s.tree.get();
  field.band = 2 * median_spacing(*s.tree);
  field.centre = Vec3d::Zero();
  field.radius = 1.5;
  std::vector<estimate_detail::Voter> voters;
  estimate_detail::visibility_vote(field, s.cloud.points, normals, members, 24, &voters);
  ASSERT_EQ(voters.size(), 24u);
  int up = 0, down = 0;
  for (const estimate_detail::Voter& v : voters) {
    const bool upper = s.cloud.points[v.point].z() >= 0;
    (upper ? up : down) += 1;
    EXPECT_EQ(v.sign, upper ? 1 : -1) << v.point;
  }
  EXPECT_GT(up, 5);
  EXPECT_GT(down, 5);
}

TEST(Orientation, ASphereWithAHoleStillPointsOut) {
  // Rays from points near the hole leave through it without crossing the cloud and vote the
  // wrong way; the majority must stand, and a single such voter must not seed a patch of its own.
  for (double cut : {0.9, 0.5, 0.0}) {
    Cloud c = sample::sample_sphere(1, sampled(30000, 7));
    std::vector<Vec3f> kept;
    for (const Vec3f& p : c.points)
      if (p.z() < cut) kept.push_back(p);
    c.points = kept;
    const Unoriented s(std::move(c));
    std::vector<Vec3f> n = s.normals;
    orient_normals(s.points(), n, s.graph);
    SCOPED_TRACE(cut);
    EXPECT_EQ(wrong(s, n, [&](std::size_t i) { return s.points()[i]; }), 0u);
  }
}

TEST(Orientation, ThinDiscStaysOutwardOnBothFaces) {
  // A 20 x 20 x 1 ellipsoid at a spacing of ~0.09: near its rim (radius of curvature 0.025) the
  // two faces are closer than a neighbourhood, and an edge straight across looks as good as any
  // to Hoppe's |n_i . n_j| alone: with that cost one whole face came out inward (15083 of 30000
  // wrong). The edge-elevation term keeps the traversal on each face; only points in the rim
  // zone, where the faces are less than a neighbourhood (~0.5) apart, may be wrong.
  Cloud d = sample::sample_sphere(1, sampled(30000, 5));
  const Vec3f axes(10, 10, 0.5f);
  for (Vec3f& p : d.points) p = p.cwiseProduct(axes);
  const Unoriented u(std::move(d));
  std::vector<Vec3f> n = u.normals;
  orient_normals(u.points(), n, u.graph);
  const Vec3f inv2 = axes.cwiseProduct(axes).cwiseInverse();
  std::size_t bad = 0, bad_inside = 0;
  for (std::size_t i = 0; i < n.size(); ++i)
    if (n[i].dot(u.points()[i].cwiseProduct(inv2)) <= 0) {
      ++bad;
      bad_inside += u.points()[i].head<2>().norm() < 9.f;
    }
  EXPECT_LT(bad, n.size() / 100);
  EXPECT_EQ(bad_inside, 0u);
}

TEST(Orientation, StoneToolAgreesWithTheExactNormals) {
  // Sharp edges all round the outline, where the faces meet at 24-38 degrees.
  sample::SampleOptions o = sampled(40000, 1, 0, /*normals=*/true);
  const Unoriented u(sample::sample_stone_tool(sample::make_stone_tool(1), o));
  // Only points right on an edge, whose PCA normal is the mean of the two faces', may point
  // more than 90 degrees from one face's exact normal; by rays (the default) or by the paper's
  // propagation with one flip for the whole (one component).
  for (OrientationMethod method : {OrientationMethod::visibility, OrientationMethod::outward}) {
    std::vector<Vec3f> n = u.normals;
    OrientationOptions options;
    options.method = method;
    const OrientationReport r = orient_normals(u.points(), n, u.graph, options);
    if (method == OrientationMethod::outward) {
      EXPECT_EQ(r.components, 1u);
    }
    const std::size_t bad = wrong(u, n, [&](std::size_t i) { return u.shape.cloud.normals[i]; });
    EXPECT_LT(bad, u.points().size() / 500) << bad;
  }
}

TEST(Orientation, OpenPatchesAreConsistent) {
  // Plane: no outside; the ambiguous rule makes the mean normal's largest coordinate positive.
  const Unoriented plane(sample::sample_plane(2, 1, sampled(10000, 6, 0.002)));
  std::vector<Vec3f> n = plane.normals;
  OrientationReport r = orient_normals(plane.points(), n, plane.graph);
  EXPECT_EQ(r.ambiguous_components, 1u);
  EXPECT_EQ(wrong(plane, n, [](std::size_t) { return Vec3f(0, 0, 1); }), 0u);
  // Saddle: consistent, up by the same rule.
  const Unoriented saddle(sample::sample_saddle(1, sampled(20000, 7)));
  n = saddle.normals;
  r = orient_normals(saddle.points(), n, saddle.graph);
  EXPECT_EQ(r.ambiguous_components, 1u);
  EXPECT_EQ(wrong(saddle, n, [&](std::size_t i) {
              const Vec3f& p = saddle.points()[i];
              return Vec3f(-p.x(), p.y(), 1);
            }),
            0u);
  // A spherical cap (open, 60 degrees around +z): out of the sphere, its convex side.
  Cloud cap;
  const Cloud full = sample::sample_sphere(1, sampled(40000, 8));
  for (const Vec3f& p : full.points)
    if (p.z() > 0.5f) cap.points.push_back(p);
  const Unoriented c(std::move(cap));
  n = c.normals;
  r = orient_normals(c.points(), n, c.graph);
  EXPECT_EQ(r.ambiguous_components, 0u);
  EXPECT_EQ(wrong(c, n, [&](std::size_t i) { return c.points()[i]; }), 0u);
}

TEST(Orientation, EachComponentIsFlippedOnItsOwn) {
  Cloud two = sample::sample_sphere(1, sampled(10000, 9));
  const Cloud other = sample::sample_sphere(0.5, sampled(5000, 10));
  for (const Vec3f& p : other.points) two.points.push_back(p + Vec3f(5, 0, 0));
  const Unoriented u(std::move(two));
  std::vector<Vec3f> n = u.normals;
  const OrientationReport r = orient_normals(u.points(), n, u.graph);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(wrong(u, n, [&](std::size_t i) {
              const Vec3f& p = u.points()[i];
              return p.x() > 2.5f ? Vec3f(p - Vec3f(5, 0, 0)) : p;
            }),
            0u);
  for (std::size_t i = 0; i < n.size(); ++i) ASSERT_EQ(r.component[i] == r.component[0], u.points()[i].x() < 2.5f);
}

TEST(Orientation, NaNNormalsAreSkipped) {
  const Unoriented s(sample::sample_sphere(1, sampled(5000, 11)));
  std::vector<Vec3f> n = s.normals;
  for (std::size_t i = 0; i < n.size(); i += 7) n[i] = Vec3f::Constant(std::nanf(""));
  const OrientationReport r = orient_normals(s.points(), n, s.graph);
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (i % 7 == 0) {
      EXPECT_TRUE(std::isnan(n[i].x()));
      EXPECT_EQ(r.component[i], OrientationReport::kNone);
    } else {
      EXPECT_GT(n[i].dot(s.points()[i]), 0.f) << i;
    }
  }
}

TEST(Orientation, InputNormalsAndViewpoint) {
  const Unoriented plane(sample::sample_plane(1, 1, sampled(5000, 12)));
  // Reference normals pointing down, with a few zero ones (their points keep their sign).
  std::vector<Vec3f> reference(plane.normals.size(), Vec3f(0.1f, 0, -1));
  reference[3] = Vec3f::Zero();
  std::vector<Vec3f> n = plane.normals;
  OrientationOptions by_input;
  by_input.method = OrientationMethod::input_normals;
  orient_normals(plane.points(), n, plane.graph, by_input, &reference);
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (i == 3) continue;
    EXPECT_LT(n[i].z(), 0.f);
  }
  EXPECT_NE(test::error_of([&] { orient_normals(plane.points(), n, plane.graph, by_input); }).find("reference"),
            std::string::npos);
  OrientationOptions below;
  below.method = OrientationMethod::viewpoint;
  below.viewpoint = Vec3d(0.3, 0, -10);
  n = plane.normals;
  orient_normals(plane.points(), n, plane.graph, below);
  EXPECT_EQ(wrong(plane, n, [](std::size_t) { return Vec3f(0, 0, -1); }), 0u);
  below.viewpoint.x() = std::nan("");
  EXPECT_NE(test::error_of([&] { orient_normals(plane.points(), n, plane.graph, below); }).find("viewpoint"),
            std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
