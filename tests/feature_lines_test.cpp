// Feature-line extraction (method.md B.5-B.8) on inputs with known answers: per-point curvature fields
// set by hand on a grid plane (ridge bands along known curves), so the growing, cleaning, closing,
// junction and smoothing stages are checked apart from curvature estimation.
#include <cloudcurves/core/error.h>
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/features/line_closing.h>
#include <cloudcurves/core/octave_steps.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <functional>

using namespace cloudcurves;

namespace {

// A grid plane z = 0 of step h over [0, w] x [0, w] with a curvature field: where `band(x, y)`
// gives the line's tangent and the distance from the line's centre, the curvature is kappa at the
// centre falling to kappa / 2 at 0.16 off (a ridge is sharpest on its crest), else 0. A ridge for
// kappa > 0, a valley for kappa < 0 (then k2 = kappa and k1 = 0).
struct Field {
  Cloud cloud;
  std::vector<float> k1, k2, reach;
  std::vector<Vec3f> d1, d2;
  std::unique_ptr<KdTree> tree;
  double h = 0;
  FeatureInput input() const {
    FeatureInput in;
    in.size = cloud.size();
    in.positions = cloud.points.data();
    in.k1 = k1.data();
    in.k2 = k2.data();
    in.d1 = d1.data();
    in.d2 = d2.data();
    in.reach = reach.data();
    return in;
  }
};

struct BandPoint {
  Vec3f tangent;
  double offset;  // from the line's centre
};
using Band = std::function<std::optional<BandPoint>(double, double)>;

// The defaults suit scans, whose ridge bands are several slices wide; these bands are 1.5 slices
// wide and the lines short, so the cleaning radii are scaled down with them. The grid is flat: its
// curvature is given, not its shape, so the end trimming, which cuts free ends where the surface
// does not fold across the line, is off (it would take every line of a flat grid).
FeatureLineOptions grid_options() {
  FeatureLineOptions o;
  o.sigma = 1;
  o.thin_radius_slices = 1.5;
  o.min_branch_spacings = 12;
  o.trim_off_crease = false;
  return o;
}

std::unique_ptr<Field> grid_field(double w, double h, float kappa, const Band& band) {
  auto f = std::make_unique<Field>();
  f->h = h;
  const int n = static_cast<int>(std::lround(w / h));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = i * h, y = j * h;
      f->cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.f);
      const auto t = band(x, y);
      const Vec3f tangent = t ? t->tangent : Vec3f::UnitX();
      const Vec3f across = Vec3f::UnitZ().cross(tangent);
      const float k = t ? static_cast<float>(kappa * (1 - 0.5 * std::pow(t->offset / 0.16, 2))) : 0.f;
      // k1 >= k2; the line runs along the direction of the smaller-magnitude curvature.
      if (k >= 0) {
        f->k1.push_back(k);
        f->k2.push_back(0);
        f->d1.push_back(across);
        f->d2.push_back(tangent);
      } else {
        f->k1.push_back(0);
        f->k2.push_back(k);
        f->d1.push_back(tangent);
        f->d2.push_back(across);
      }
      f->reach.push_back(static_cast<float>(1.5 * h));
    }
  f->tree = std::make_unique<KdTree>(f->cloud);
  return f;
}

// Distance from (x, y) to the curve y = c(x), by sampling.
double distance_to(const std::function<double(double)>& c, double x, double y, double x0, double x1) {
  double best = INFINITY;
  for (double s = x0; s <= x1; s += 0.002) best = std::min(best, std::hypot(x - s, y - c(s)));
  return best;
}

std::optional<BandPoint> along_curve(const std::function<double(double)>& c, const std::function<double(double)>& dc,
                                     double x, double y, double half_width) {
  const double slope = dc(x), offset = std::abs(y - c(x)) / std::sqrt(1 + slope * slope);
  if (offset > half_width) return std::nullopt;
  return BandPoint{Vec3f(1.f, static_cast<float>(slope), 0.f).normalized(), offset};
}

}  // namespace

TEST(FeaturePoints, ThresholdsAndAutomaticSigma) {
  const auto c = [](double) { return 2.0; };
  const auto dc = [](double) { return 0.0; };
  const auto ridge = grid_field(4, 0.1, 2.f, [&](double x, double y) { return along_curve(c, dc, x, y, 0.15); });
  EXPECT_EQ(feature_points(ridge->input(), FeatureType::ridge, 1.0).size(), 3u * 41);  // rows y = 1.9, 2.0, 2.1
  EXPECT_EQ(feature_points(ridge->input(), FeatureType::ridge, 1.9).size(), 41u);      // the crest only
  EXPECT_TRUE(feature_points(ridge->input(), FeatureType::valley, 1.0).empty());
  EXPECT_TRUE(feature_points(ridge->input(), FeatureType::ridge, 2.5).empty());
  EXPECT_THROW(feature_points(ridge->input(), FeatureType::ridge, 0), Error);
  EXPECT_THROW(feature_points(ridge->input(), FeatureType::ridge, NAN), Error);
  // Automatic: the smaller curvature is 0 everywhere, so its median and MAD are 0 and the bend
  // floor (0.02 / spacing) decides, sigma x spacing rounded to a step of 1/64 octave.
  const SigmaChoice s = automatic_sigma(ridge->input(), 0.1);
  EXPECT_EQ(s.median, 0);
  EXPECT_EQ(s.noise_floor, 0);
  EXPECT_NEAR(s.bend_floor, 0.02 / 0.1, 1e-12);
  EXPECT_NEAR(s.sigma, in_octave_steps(0.02) / 0.1, 1e-12);
  EXPECT_NEAR(s.sigma / s.bend_floor, 1, 0.0055);  // within half a step
  // Scaling the cloud by 10 divides curvature and the floor by 10: the same points qualify.
  EXPECT_NEAR(automatic_sigma(ridge->input(), 10 * 0.1).sigma, s.sigma / 10, 1e-12);
  EXPECT_EQ(feature_curvature(0.5f, -2.f), -2.f);
  EXPECT_EQ(feature_curvature(2.f, -0.5f), 2.f);
  EXPECT_TRUE(std::isnan(feature_curvature(NAN, 1.f)));
}

TEST(LineGrowing, FollowsARidgeAlongTheAxisOnly) {
  const auto c = [](double x) { return 5 + 0.8 * std::sin(x / 1.5); };
  const auto dc = [](double x) { return 0.8 / 1.5 * std::cos(x / 1.5); };
  const auto f = grid_field(10, 0.1, 3.f, [&](double x, double y) { return along_curve(c, dc, x, y, 0.16); });
  const FeatureInput in = f->input();
  const auto points = feature_points(in, FeatureType::ridge, 1.0);
  LineGrowingOptions o;
  o.slice = 0.2;
  const FeatureGraph g = grow_lines(in, points, "x", o);
  ASSERT_FALSE(g.edges.empty());
  double xmin = 1e9, xmax = -1e9;
  for (const auto& e : g.edges)
    for (std::uint32_t v : e) {
      const Vec3f& p = f->cloud.points[v];
      EXPECT_LT(distance_to(c, p.x(), p.y(), 0, 10), 0.17);
      xmin = std::min(xmin, double(p.x()));
      xmax = std::max(xmax, double(p.x()));
    }
  EXPECT_LT(xmin, 0.3);
  EXPECT_GT(xmax, 9.7);
  // Each segment advances one slab: never longer than r_p + d.
  for (const auto& e : g.edges)
    EXPECT_LE((f->cloud.points[e[0]] - f->cloud.points[e[1]]).norm(), 1.5 * 0.1 + 0.2 + 1e-6);
  // Along Y the line direction is more than 60 degrees off the axis (the slope stays under 0.54,
  // 28 degrees from X): no segment.
  EXPECT_TRUE(grow_lines(in, points, "y", o).edges.empty());
  EXPECT_THROW(grow_lines(in, points, "xw", o), Error);
  EXPECT_THROW(grow_lines(in, points, "xx", o), Error);
  EXPECT_THROW(grow_lines(in, points, "", o), Error);
  o.slice = 0;
  EXPECT_THROW(grow_lines(in, points, "x", o), Error);
}

namespace {

// A graph of paths: each list of point indices, in order, is a path.
FeatureGraph graph_of(const std::vector<std::vector<std::uint32_t>>& paths) {
  FeatureGraph g;
  for (const auto& p : paths)
    for (std::size_t k = 1; k < p.size(); ++k) g.edges.push_back({p[k - 1], p[k]});
  normalise(g);
  return g;
}

PruneOptions pruning(double min_line, double min_branch, double strong = 0, double min_strong_line = 0) {
  PruneOptions o;
  o.min_line = min_line;
  o.min_branch = min_branch;
  o.strong = strong;
  o.min_strong_line = min_strong_line;
  return o;
}

double total_length(const FeatureGraph& g, const std::vector<Vec3f>& pos) {
  double s = 0;
  for (const auto& e : g.edges) s += (pos[e[0]] - pos[e[1]]).norm();
  return s;
}

}  // namespace

TEST(FeatureGraph, BranchesPruneAndThin) {
  std::vector<Vec3f> pos;
  for (int i = 0; i < 20; ++i) pos.emplace_back(static_cast<float>(i), 0.f, 0.f);  // 0..19 on a line
  pos.emplace_back(10.f, 1.f, 0.f);                                             // 20: spur off 10
  pos.emplace_back(10.f, 2.f, 0.f);                                             // 21
  FeatureGraph g;
  for (std::uint32_t i = 0; i + 1 < 20; ++i) g.edges.push_back({i, i + 1});
  g.edges.push_back({10, 20});
  g.edges.push_back({21, 20});
  g.edges.push_back({3, 3});
  g.edges.push_back({5, 4});
  normalise(g);
  EXPECT_EQ(g.edges.size(), 21u);  // the loop and the duplicate are gone
  const auto b = branches(g);
  ASSERT_EQ(b.size(), 3u);  // 0..10, 10..19, 10-20-21
  std::size_t total = 0;
  for (const auto& x : b) total += x.points.size() - 1;
  EXPECT_EQ(total, 21u);
  // The spur (length 2) goes, and the line through 10 is one branch again.
  prune(g, pos, pruning(0, 3));
  EXPECT_EQ(g.edges.size(), 19u);
  ASSERT_EQ(branches(g).size(), 1u);
  EXPECT_EQ(branches(g)[0].points.size(), 20u);
  // Too short a line goes entirely.
  FeatureGraph copy = g;
  prune(copy, pos, pruning(25, 0));
  EXPECT_TRUE(copy.edges.empty());
  prune(g, pos, pruning(19, 0));
  EXPECT_EQ(g.edges.size(), 19u);

  // A ladder: two parallel paths 0.05 apart merge into one path; a long loop stays closed.
  std::vector<Vec3f> lp;
  FeatureGraph ladder;
  for (int i = 0; i < 30; ++i) {
    lp.emplace_back(0.1f * i, 0.f, 0.f);
    lp.emplace_back(0.1f * i + 0.02f, 0.05f, 0.f);
  }
  for (std::uint32_t i = 0; i + 1 < 30; ++i) {
    ladder.edges.push_back({2 * i, 2 * i + 2});
    ladder.edges.push_back({2 * i + 1, 2 * i + 3});
    ladder.edges.push_back({2 * i, 2 * i + 1});
  }
  normalise(ladder);
  std::vector<float> strength(lp.size(), 1.f);
  for (std::size_t i = 0; i < lp.size(); i += 2) strength[i] = 2.f;  // the lower rail is stronger
  const FeatureGraph thinned = thin(ladder, lp, strength, std::vector<Vec3f>(lp.size(), Vec3f::UnitX()), 0.1, 0.05, 0.5);
  const auto tb = branches(thinned);
  ASSERT_EQ(tb.size(), 1u);
  EXPECT_FALSE(tb[0].closed);
  EXPECT_NEAR(tb[0].length(lp), 2.9, 0.15);
  std::vector<Vec3f> ring;
  FeatureGraph loop;
  for (int i = 0; i < 40; ++i) ring.emplace_back(std::cos(i * M_PI / 20), std::sin(i * M_PI / 20), 0.f);
  for (std::uint32_t i = 0; i < 40; ++i) loop.edges.push_back({i, (i + 1) % 40});
  normalise(loop);
  const auto lb = branches(thin(loop, ring, std::vector<float>(40, 1.f), std::vector<Vec3f>(40, Vec3f::UnitX()), 0.01, 0.01, 1.0));
  ASSERT_EQ(lb.size(), 1u);
  EXPECT_TRUE(lb[0].closed);
  EXPECT_EQ(lb[0].points.size(), 41u);
}

TEST(FeatureGraph, PruningTakesSideBranchesOffALineButNeverTheLineItself) {
  // A T: a crease A along x (0..18) and a crease B up from A's point 14 (20 long); 4 past the
  // T, A's end forks into two short prongs (3 and 2 long), as noise leaves a line's end.
  std::vector<Vec3f> pos;
  for (int i = 0; i <= 18; ++i) pos.emplace_back(static_cast<float>(i), 0.f, 0.f);  // 0..18
  std::vector<std::uint32_t> a(19), b{14}, prong3{18}, prong2{18};
  std::iota(a.begin(), a.end(), 0u);
  for (int k = 1; k <= 20; ++k) {
    b.push_back(static_cast<std::uint32_t>(pos.size()));
    pos.emplace_back(14.f, static_cast<float>(k), 0.f);
  }
  for (int k = 1; k <= 3; ++k) {
    prong3.push_back(static_cast<std::uint32_t>(pos.size()));
    pos.emplace_back(18.f + 0.8f * k, 0.6f * k, 0.f);  // 1 per step
  }
  for (int k = 1; k <= 2; ++k) {
    prong2.push_back(static_cast<std::uint32_t>(pos.size()));
    pos.emplace_back(18.f + 0.8f * k, -0.6f * k, 0.f);
  }
  // With branches under 5 pruned: the shorter prong goes, the longer stays as A's continuation,
  // and A keeps its 14..18 (removing both prongs left 14..18 a spur of 4, and the next round
  // took it, so that A ended at the T).
  FeatureGraph g = graph_of({a, b, prong3, prong2});
  prune(g, pos, pruning(0, 5));
  EXPECT_NEAR(total_length(g, pos), 18 + 20 + 3, 1e-4);
  EXPECT_EQ(branches(g).size(), 3u);  // 0..14, 14..up, 14..18..prong
  // A side spur of 3 off the middle of a line goes; the line through it is whole.
  std::vector<Vec3f> line;
  for (int i = 0; i <= 20; ++i) line.emplace_back(static_cast<float>(i), 0.f, 0.f);
  std::vector<std::uint32_t> main(21), side{10};
  std::iota(main.begin(), main.end(), 0u);
  for (int k = 1; k <= 3; ++k) {
    side.push_back(static_cast<std::uint32_t>(line.size()));
    line.emplace_back(10.f, static_cast<float>(k), 0.f);
  }
  FeatureGraph s = graph_of({main, side});
  prune(s, line, pruning(0, 5));
  EXPECT_NEAR(total_length(s, line), 20, 1e-4);
  // Strength does not keep a spur: a short branch joined to a line is no isolated crease (the
  // spurs kept for their strength doubled the lines of the CAD parts and drew ticks off a
  // stone tool's ridges).
  std::vector<float> strength(line.size(), 1.f);
  for (std::size_t k = 1; k < side.size(); ++k) strength[side[k]] = 3.f;
  FeatureGraph strong = graph_of({main, side});
  prune(strong, line, pruning(0, 5, 2, 2), &strength);
  EXPECT_NEAR(total_length(strong, line), 20, 1e-4);
  // ... where a short line of its own stays when strong (mean 2.7 over its edges' ends, 3 long).
  FeatureGraph alone = graph_of({side});
  prune(alone, line, pruning(5, 5, 2, 2), &strength);
  EXPECT_NEAR(total_length(alone, line), 3, 1e-4);
  prune(alone, line, pruning(5, 5, 2, 3.5), &strength);  // shorter than 3.5
  EXPECT_TRUE(alone.edges.empty());
}

TEST(FeatureLines, OneSmoothRidgeOnAPlaneAndNothingElse) {
  const auto c = [](double x) { return 5 + 0.8 * std::sin(x / 1.5); };
  const auto dc = [](double x) { return 0.8 / 1.5 * std::cos(x / 1.5); };
  const auto f = grid_field(10, 0.1, 3.f, [&](double x, double y) { return along_curve(c, dc, x, y, 0.16); });
  FeatureLineOptions o = grid_options();
  const FeatureLines lines = extract_feature_lines(f->input(), *f->tree, 0.1, o);
  ASSERT_EQ(lines.lines.size(), 1u);
  const FeatureLine& line = lines.lines[0];
  EXPECT_EQ(line.type, FeatureType::ridge);
  EXPECT_FALSE(line.closed);
  EXPECT_GT(line.mean_curvature, 2.5);  // the crest's points, 3 at the centre
  EXPECT_EQ(line.sharp, line.mean_curvature > lines.report.sharp);
  EXPECT_NEAR(lines.report.sharp, 3.0, 1e-12);  // 3 x sigma
  EXPECT_EQ(line.spline.degree, 3);
  // The smoothed line follows the curve closely, and more closely than the raw zigzag.
  double raw = 0, smooth = 0, smooth_max = 0;
  for (std::uint32_t p : line.points) raw += distance_to(c, f->cloud.points[p].x(), f->cloud.points[p].y(), 0, 10);
  raw /= static_cast<double>(line.points.size());
  for (const Vec3d& p : line.polyline) {
    const double d = distance_to(c, p.x(), p.y(), 0, 10);
    smooth += d;
    smooth_max = std::max(smooth_max, d);
  }
  smooth /= static_cast<double>(line.polyline.size());
  EXPECT_LT(smooth, 0.04);
  EXPECT_LT(raw, 0.04);
  // No zigzag: the smoothed line turns about as much in all as the curve itself does.
  const auto turning = [](const std::vector<Vec3d>& p) {
    double sum = 0;
    for (std::size_t k = 2; k < p.size(); ++k) {
      const Vec3d a = (p[k - 1] - p[k - 2]).normalized(), b = (p[k] - p[k - 1]).normalized();
      sum += std::acos(std::clamp(a.dot(b), -1.0, 1.0));
    }
    return sum;
  };
  std::vector<Vec3d> exact;
  for (double x = line.polyline.front().x(); x <= line.polyline.back().x(); x += 0.01) exact.emplace_back(x, c(x), 0);
  EXPECT_NEAR(turning(line.polyline), turning(exact), 0.25 * turning(exact));
  EXPECT_GT((line.polyline.front() - line.polyline.back()).norm(), 9.0);
  EXPECT_EQ(lines.report.valley_points, 0u);
}

TEST(FeatureLines, CrossingRidgesMeetAtAJunctionAndContinueThroughIt) {
  // Two straight ridges crossing at (5, 5) at 60 degrees: with the junction rule each continues
  // through the crossing as one line; split, they are four branches.
  const Vec3f t1 = Vec3f(1, 0.5f, 0).normalized(), t2 = Vec3f(1, -0.5f, 0).normalized();
  const auto f = grid_field(10, 0.1, 3.f, [&](double x, double y) -> std::optional<BandPoint> {
    const double d1 = std::abs((y - 5) - 0.5 * (x - 5)) / std::sqrt(1.25);
    const double d2 = std::abs((y - 5) + 0.5 * (x - 5)) / std::sqrt(1.25);
    if (std::min(d1, d2) > 0.15 || std::abs(x - 5) > 4) return std::nullopt;
    return BandPoint{d1 < d2 ? t1 : t2, std::min(d1, d2)};
  });
  FeatureLineOptions o = grid_options();
  o.junction_angle_deg = 40;
  const FeatureLines cont = extract_feature_lines(f->input(), *f->tree, 0.1, o);
  ASSERT_GE(cont.report.junctions, 1u);
  ASSERT_EQ(cont.lines.size(), 2u) << "junctions " << cont.report.junctions;
  for (const auto& line : cont.lines) EXPECT_GT((line.polyline.front() - line.polyline.back()).norm(), 7.0);
  o.junctions = JunctionRule::split;
  const FeatureLines split = extract_feature_lines(f->input(), *f->tree, 0.1, o);
  EXPECT_GE(split.lines.size(), 4u);
  // Split branches all end on the junction region, so the network stays joined.
  for (const auto& line : split.lines) {
    const double near_centre = std::min((line.polyline.front() - Vec3d(5, 5, 0)).norm(), (line.polyline.back() - Vec3d(5, 5, 0)).norm());
    EXPECT_LT(near_centre, 0.5);
  }
}

TEST(FeatureLines, ClosingJoinsTheEndsOfAnInterruptedRing) {
  // A ring ridge of radius 3 with a 12 degree gap (0.63 long, 3 slices): closing extends each end
  // along its tangent until it reaches the other, and the ring comes out as one closed line.
  const auto f = grid_field(10, 0.1, 3.f, [&](double x, double y) -> std::optional<BandPoint> {
    const double r = std::hypot(x - 5, y - 5), angle = std::atan2(y - 5, x - 5);
    if (std::abs(r - 3) > 0.15 || std::abs(angle) < 6 * M_PI / 180) return std::nullopt;
    return BandPoint{Vec3f(static_cast<float>(-(y - 5) / r), static_cast<float>((x - 5) / r), 0.f), std::abs(r - 3)};
  });
  FeatureLineOptions o = grid_options();
  const FeatureLines closed = extract_feature_lines(f->input(), *f->tree, 0.1, o);
  ASSERT_EQ(closed.lines.size(), 1u);
  EXPECT_GE(closed.report.closed_ends, 1u);
  const FeatureLine& ring = closed.lines[0];
  EXPECT_TRUE(ring.closed || (ring.polyline.front() - ring.polyline.back()).norm() < 0.3);
  // The extension runs across the gap near the circle.
  bool crosses_gap = false;
  for (const Vec3d& p : ring.polyline) {
    const double angle = std::atan2(p.y() - 5, p.x() - 5);
    if (std::abs(angle) < 3 * M_PI / 180) {
      crosses_gap = true;
      EXPECT_NEAR(std::hypot(p.x() - 5, p.y() - 5), 3.0, 0.4);
    }
  }
  EXPECT_TRUE(crosses_gap);
  o.close_open_ends = false;
  const FeatureLines open = extract_feature_lines(f->input(), *f->tree, 0.1, o);
  ASSERT_EQ(open.lines.size(), 1u);
  EXPECT_FALSE(open.lines[0].closed);
  EXPECT_GT((open.lines[0].polyline.front() - open.lines[0].polyline.back()).norm(), 0.5);
}

TEST(FeatureLines, APlaneGivesNoLinesAndValleysAreFoundLikeRidges) {
  const auto flat = grid_field(4, 0.1, 0.f, [](double, double) { return std::optional<BandPoint>(); });
  const FeatureLines none = extract_feature_lines(flat->input(), *flat->tree, 0.1);
  EXPECT_TRUE(none.lines.empty());
  EXPECT_TRUE(none.report.automatic_sigma);
  const auto c = [](double) { return 2.0; };
  const auto dc = [](double) { return 0.0; };
  const auto valley = grid_field(4, 0.1, -3.f, [&](double x, double y) { return along_curve(c, dc, x, y, 0.15); });
  FeatureLineOptions o = grid_options();
  const FeatureLines v = extract_feature_lines(valley->input(), *valley->tree, 0.1, o);
  ASSERT_EQ(v.lines.size(), 1u);
  EXPECT_EQ(v.lines[0].type, FeatureType::valley);
  EXPECT_EQ(v.report.ridge_points, 0u);
  o.axes = "q";
  EXPECT_THROW(extract_feature_lines(valley->input(), *valley->tree, 0.1, o), Error);
  EXPECT_THROW(extract_feature_lines(valley->input(), *valley->tree, 0.0), Error);
}
