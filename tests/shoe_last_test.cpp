// The sample last reads as a last (its measurements are where they are said to be; left mirrors
// right) and its style lines lie on it: exactly as computed, and drawn onto a sampled cloud; the
// featherline follows the rounded edge where the surface turns most; the topline goes round the
// opening.
#include <cloudcurves/core/error.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/sample/random.h>
#include <cloudcurves/sample/shoe_last.h>
#include <cloudcurves/sample/shoe_last_style.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace cloudcurves;
using namespace cloudcurves::sample;

namespace {

SampleOptions opts(std::size_t n, std::uint64_t seed) {
  SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.normals = true;
  return o;
}

// Euclidean distance from p (near the surface) to the exact surface: Newton steps along the field's
// gradient to the foot point.
double surface_distance(const ShoeLast& last, const Vec3d& p) {
  Vec3d q = p;
  for (int i = 0; i < 30; ++i) {
    const double f = last.field(q);
    const Vec3d g = last.field_gradient(q);
    q -= (f / g.squaredNorm()) * g;
    if (std::abs(f) < 1e-14) break;
  }
  return (q - p).norm();
}

std::map<std::string, StyleLine> lines_by_name(const ShoeLast& last) {
  std::map<std::string, StyleLine> out;
  for (StyleLine& l : shoe_last_style_lines(last)) out[l.name] = std::move(l);
  return out;
}

}  // namespace

TEST(ShoeLastShape, MeasurementsAreWhereTheShapeSaysTheyAre) {
  const ShoeLast& last = shoe_last();
  const ShoeLastShape& a = last.shape();
  const Box3d box = last.bounding_box();
  EXPECT_NEAR(box.min.x(), a.heel_back, 0.5);
  EXPECT_NEAR(box.max.x(), a.heel_back + a.length, 0.5);
  EXPECT_NEAR(box.min.z(), a.ground, 0.2);                    // the ball tread stands on the ground
  EXPECT_NEAR(box.max.z(), a.ground + a.cone_height, 3);      // the cone's top
  EXPECT_NEAR(box.extent().y(), a.ball_width, 3);
  const Cloud c = sample_shoe_last(last, opts(100000, 5));
  const double L = a.length, xh = a.heel_back;
  double heel_low = 1e9, toe_low = 1e9, cone_top = -1e9, low_x = 0, low_z = 1e9, top_x = 0;
  double medial_waist = 0, lateral_waist = 0;
  // Highest point in 10 mm bins along x, for the top profile.
  std::vector<double> top(28, -1e9);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Vec3d p = c.world(i);
    const double s = (p.x() - xh) / L;
    if (s > 0.05 && s < 0.15) heel_low = std::min(heel_low, p.z());
    if (s > 0.97) toe_low = std::min(toe_low, p.z());
    if (p.z() < low_z) low_z = p.z(), low_x = s;
    if (p.z() > cone_top) cone_top = p.z(), top_x = s;
    if (s > 0.42 && s < 0.48) medial_waist = std::max(medial_waist, p.y()), lateral_waist = std::max(lateral_waist, -p.y());
    const int bin = std::clamp(static_cast<int>((p.x() - xh) / 10), 0, 27);
    top[bin] = std::max(top[bin], p.z());
  }
  // Heel seat raised by the heel height (its featherline rounds off the lowest millimetres).
  EXPECT_NEAR(heel_low, a.ground + a.heel_height, 2.0);
  // Toe spring: the bottom under the toe tip is lifted by about the toe spring.
  EXPECT_GT(toe_low, a.ground + 0.7 * a.toe_spring);
  EXPECT_LT(toe_low, a.ground + a.toe_spring + 0.5 * a.toe_height);
  // The lowest point is on the ball tread, the highest on the cone, at the back.
  EXPECT_GT(low_x, a.ball_position - 0.2);
  EXPECT_LT(low_x, a.ball_position + 0.1);
  EXPECT_LT(top_x, 0.35);
  // The instep rises from the toe box to the cone: the top climbs bin by bin from the tip back to
  // a third of the length.
  for (int b = 26; b > 9; --b) EXPECT_GT(top[b - 1], top[b]) << "bin " << b;
  EXPECT_NEAR(top[13], a.ground + a.instep_height, 8);  // 47% of the length
  // A right last is fuller on its medial side (+y) at the waist.
  EXPECT_GT(medial_waist, lateral_waist + 3);
}

TEST(ShoeLastShape, LeftIsTheMirrorImageOfRight) {
  ShoeLastShape left_shape;
  left_shape.side = LastSide::left;
  const ShoeLast right, left(left_shape);
  EXPECT_DOUBLE_EQ(left.centre.y(), -right.centre.y());
  Rng rng(11);
  for (int k = 0; k < 2000; ++k) {
    const Vec3d p(rng.uniform(-130, 160), rng.uniform(-60, 60), rng.uniform(-30, 100));
    const Vec3d mirror(p.x(), -p.y(), p.z());
    ASSERT_NEAR(left.field(mirror), right.field(p), 1e-12) << p.transpose();
    const Vec3d gr = right.field_gradient(p), gl = left.field_gradient(mirror);
    ASSERT_LT((gl - Vec3d(gr.x(), -gr.y(), gr.z())).norm(), 1e-12 * (1 + gr.norm()));
  }
  const auto r = shoe_last_style_lines(right), l = shoe_last_style_lines(left);
  ASSERT_EQ(r.size(), l.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(r[i].points.size(), l[i].points.size());
    for (std::size_t k = 0; k < r[i].points.size(); ++k)
      EXPECT_LT((l[i].points[k] - Vec3d(r[i].points[k].x(), -r[i].points[k].y(), r[i].points[k].z())).norm(), 1e-8);
  }
}

TEST(ShoeLastShape, MeasurementsChangeTheLastAndBadOnesAreRefused) {
  ShoeLastShape tall;
  tall.heel_height = 35;
  tall.toe_spring = 20;
  const ShoeLast high(tall);
  // The heel seat follows the heel height: the lowest point in the heel's first tenth.
  double heel_low = 1e9;
  const Cloud c = sample_shoe_last(high, opts(20000, 2));
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.world(i).x() < tall.heel_back + 0.15 * tall.length && c.world(i).x() > tall.heel_back + 0.05 * tall.length)
      heel_low = std::min(heel_low, c.world(i).z());
  EXPECT_NEAR(heel_low, tall.ground + 35, 2.0);
  for (auto bad : std::vector<std::pair<const char*, ShoeLastShape>>{
           {"length", [] { ShoeLastShape s; s.length = 0; return s; }()},
           {"heel_width", [] { ShoeLastShape s; s.heel_width = 120; return s; }()},
           {"ball_position", [] { ShoeLastShape s; s.ball_position = 0.95; return s; }()},
           {"cone_height", [] { ShoeLastShape s; s.cone_height = 60; return s; }()},
           {"heel_height", [] { ShoeLastShape s; s.heel_height = -1; return s; }()},
           {"feather_sharpness", [] { ShoeLastShape s; s.feather_sharpness = 2; return s; }()},
       }) {
    try {
      ShoeLast last(bad.second);
      ADD_FAILURE() << bad.first << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad.first), std::string::npos) << e.what();
    }
  }
}

TEST(ShoeLastStyle, LinesLieOnTheSurfaceWhereTheyShould) {
  const ShoeLast& last = shoe_last();
  const ShoeLastShape& a = last.shape();
  auto lines = lines_by_name(last);
  for (const char* name : {"topline", "vamp", "quarter_lateral", "quarter_medial", "featherline"}) {
    ASSERT_TRUE(lines.count(name)) << name;
    const StyleLine& l = lines[name];
    ASSERT_GE(l.points.size(), 8u) << name;
    for (std::size_t i = 0; i < l.points.size(); ++i) {
      EXPECT_LT(surface_distance(last, l.points[i]), 1e-8) << name << " " << i;
      EXPECT_NEAR(l.normals[i].norm(), 1, 1e-12);
    }
  }
  const StyleLine& top = lines["topline"];
  const StyleLine& feather = lines["featherline"];
  EXPECT_TRUE(top.closed);
  EXPECT_TRUE(feather.closed);
  // The topline goes round the back of the heel, down both sides and over the instep at the throat.
  double back = 1e9, front = -1e9, front_y = 0, lateral = 0, medial = 0;
  for (const Vec3d& p : top.points) {
    if (p.x() < back) back = p.x();
    if (p.x() > front) front = p.x(), front_y = p.y();
    lateral = std::min(lateral, p.y());
    medial = std::max(medial, p.y());
    EXPECT_GT(p.z(), a.ground + a.heel_height + 30);  // well above the featherline
  }
  EXPECT_LT(back, a.heel_back + 6);
  EXPECT_GT(front, a.heel_back + 0.45 * a.length);
  EXPECT_NEAR(front_y, last.section(front).centre_y, 2);
  EXPECT_LT(lateral, -20);
  EXPECT_GT(medial, 20);
  // Consecutive points are close: the loop does not jump across the opening.
  for (std::size_t i = 0; i < top.points.size(); ++i)
    EXPECT_LT((top.points[i] - top.points[(i + 1) % top.points.size()]).norm(), 30) << i;
  // The featherline goes all round the bottom, under the heel's back and the toe's nose (their
  // rounding is wider along the length: the ends' blend scales with the half-length).
  double fmin = 1e9, fmax = -1e9;
  for (const Vec3d& p : feather.points) fmin = std::min(fmin, p.x()), fmax = std::max(fmax, p.x());
  EXPECT_LT(fmin, a.heel_back + 12);
  EXPECT_GT(fmax, a.heel_back + a.length - 12);
  // The quarter lines run from the topline down to the featherline.
  for (const char* name : {"quarter_lateral", "quarter_medial"}) {
    const StyleLine& q = lines[name];
    EXPECT_NE(std::find(top.points.begin(), top.points.end(), q.points.front()), top.points.end())
        << name << " does not start on the topline";
    double gap = 1e9;
    for (std::size_t i = 0; i < feather.points.size(); ++i) {
      const Vec3d& p0 = feather.points[i];
      const Vec3d& p1 = feather.points[(i + 1) % feather.points.size()];
      const Vec3d e = p1 - p0;
      const double t = std::clamp((q.points.back() - p0).dot(e) / e.squaredNorm(), 0.0, 1.0);
      gap = std::min(gap, (q.points.back() - (p0 + t * e)).norm());
    }
    EXPECT_LT(gap, 1e-9) << name;
  }
}

TEST(ShoeLastStyle, FeatherlineFollowsTheEdgeWhereTheSurfaceTurnsMost) {
  const ShoeLast& last = shoe_last();
  const StyleLine feather = lines_by_name(last)["featherline"];
  const std::size_t n = feather.points.size();
  const double tip = last.shape().heel_back + last.shape().length;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d p = feather.points[i], nn = feather.normals[i];
    // At the toe tip the section across the line is the side profile, where the nose's rounding
    // above the line turns faster than the edge: not tested there.
    if (p.x() > tip - 12) continue;
    const Vec3d tangent = (feather.points[(i + 1) % n] - feather.points[(i + n - 1) % n]).normalized();
    // The section across the edge: rays from 8 mm inside, in the plane normal to the line.
    const Vec3d u = (nn - nn.dot(tangent) * tangent).normalized(), w = tangent.cross(u);
    const Vec3d inside = p - 8 * u;
    std::vector<Vec3d> q;
    const int m = 161;
    for (int k = 0; k < m; ++k) {
      const double beta = (-80 + 160.0 * k / (m - 1)) * M_PI / 180;
      q.push_back(*last.exit_point(inside, std::cos(beta) * u + std::sin(beta) * w));
    }
    // Curvature of the section from the turning of the exact normals per arc length.
    double best = 0, flank = 0;
    Vec3d at = q[0];
    std::vector<double> kappa(m, 0);
    for (int k = 1; k + 1 < m; ++k) {
      const double turn = std::acos(std::clamp(last.normal_at(q[k - 1]).dot(last.normal_at(q[k + 1])), -1.0, 1.0));
      kappa[k] = turn / (q[k + 1] - q[k - 1]).norm();
      if (kappa[k] > best) best = kappa[k], at = q[k];
    }
    // The bottom and the side 10 mm either side of the line.
    for (int sense : {-1, 1})
      for (int k = m / 2; k > 0 && k + 1 < m; k += sense)
        if ((q[k] - p).norm() >= 10) {
          flank = std::max(flank, kappa[k]);
          break;
        }
    EXPECT_LT((at - p).norm(), 2.0) << "featherline point " << i << " is off the edge";
    EXPECT_GT(best, 0.1) << i;           // a rounding radius under 10 mm: a fairly sharp edge
    EXPECT_GT(best, 3 * flank) << i;     // much sharper than the bottom and the side beside it
  }
}

TEST(ShoeLastStyle, DrawnOntoTheSampledCloudTheLinesLieOnIt) {
  const ShoeLast& last = shoe_last();
  Cloud cloud = sample_shoe_last(last, opts(200000, 7));
  const ProjectionContext context(cloud);
  const double h = context.spacing();
  // Plain projections of the spline's nodes (gamma 0) land on the cloud; the default smoothing
  // (gamma 0.5) moves nodes along their rays towards a shorter chain, a little off it.
  for (const double gamma : {0.0, 0.5})
    for (const StyleDesign& d : shoe_last_style_design(last)) {
      DrawOptions options;
      options.gamma = gamma;
      const DrawnCurve drawn = draw_curve(context, d.polyline, options);
      ASSERT_EQ(drawn.status, CurveStatus::complete) << d.id;
      ASSERT_GE(drawn.points.size(), 20u) << d.id;
      double worst = 0;
      for (const Vec3d& p : drawn.points) worst = std::max(worst, surface_distance(last, p + cloud.origin));
      const double bound = gamma == 0 ? 0.25 : 1.0;
      EXPECT_LT(worst, bound * h) << d.id << " gamma " << gamma << ": a drawn point is " << worst
                                  << " from the surface (spacing " << h << ")";
      // Closed lines end where they start.
      if (d.id == "topline" || d.id == "featherline") {
        EXPECT_LT((drawn.points.front() - drawn.points.back()).norm(), 0.25 * h) << d.id;
      }
    }
  EXPECT_THROW(shoe_last_style_design(last, 0), Error);
}
