// Splines (spline/): tridiagonal and banded solvers against dense Eigen solves, B-spline
// evaluation, global interpolation (P&T A9.1), least squares with end points interpolated
// (P&T A9.7) and adaptive discretisation.
#include <cloudcurves/core/error.h>
#include <cloudcurves/spline/bspline.h>
#include <cloudcurves/spline/discretise.h>
#include <cloudcurves/spline/fit.h>
#include <cloudcurves/spline/interpolate.h>
#include <cloudcurves/spline/linear.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

std::vector<Vec3d> random_points(std::size_t n, std::uint64_t seed) {
  test::Rng rng(seed);
  std::vector<Vec3d> pts(n);
  for (auto& p : pts) p = Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return pts;
}

double distance_to_segment(const Vec3d& x, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (x - (a + t * ab)).norm();
}

// ------------------------------------------------------------------------------------------
// Linear solvers

TEST(SplineLinear, SpdTridiagonalEqualsDenseSolve) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Rng rng(seed);
    const std::size_t n = 1 + seed % 37;
    // Random SPD tridiagonal: B^T B + I restricted to tridiagonal need not be SPD, so build it
    // diagonally dominant with random signs, plus some weakly dominant rows like method.md eq. 17's.
    std::vector<double> diag(n), off(n > 0 ? n - 1 : 0), rhs(n);
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t i = 0; i + 1 < n; ++i) off[i] = rng.uniform(-1, 1);
    for (std::size_t i = 0; i < n; ++i) {
      const double left = i > 0 ? std::abs(off[i - 1]) : 0, right = i + 1 < n ? std::abs(off[i]) : 0;
      diag[i] = left + right + rng.uniform(0.01, 1);
      rhs[i] = rng.uniform(-10, 10);
      dense(i, i) = diag[i];
      if (i + 1 < n) dense(i, i + 1) = dense(i + 1, i) = off[i];
    }
    const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(rhs.data(), n);
    const Eigen::VectorXd expect = dense.ldlt().solve(b);
    const std::vector<double> x = solve_spd_tridiagonal(diag, off, rhs);
    std::vector<double> sub(n, 0.0), super(n, 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i) super[i] = sub[i + 1] = off[i];
    const std::vector<double> y = solve_tridiagonal(sub, diag, super, rhs);
    ASSERT_EQ(x.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(x[i], expect[i], 1e-10 * (1 + std::abs(expect[i])));
      EXPECT_NEAR(y[i], expect[i], 1e-10 * (1 + std::abs(expect[i])));
    }
  }
}

TEST(SplineLinear, ThomasEqualsDenseSolveForNonSymmetricDominantSystems) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Rng rng(seed * 977);
    const std::size_t n = 2 + seed * 3;
    std::vector<double> sub(n), diag(n), super(n), rhs(n);
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t i = 0; i < n; ++i) {
      sub[i] = i > 0 ? rng.uniform(-1, 1) : 0;
      super[i] = i + 1 < n ? rng.uniform(-1, 1) : 0;
      diag[i] = (rng.uniform() < 0.5 ? -1 : 1) * (std::abs(sub[i]) + std::abs(super[i]) + rng.uniform(0.1, 1));
      rhs[i] = rng.uniform(-1, 1);
      dense(i, i) = diag[i];
      if (i > 0) dense(i, i - 1) = sub[i];
      if (i + 1 < n) dense(i, i + 1) = super[i];
    }
    const Eigen::VectorXd expect = dense.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), n));
    const std::vector<double> x = solve_tridiagonal(sub, diag, super, rhs);
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], expect[i], 1e-10 * (1 + std::abs(expect[i])));
  }
}

TEST(SplineLinear, BandedEqualsDenseSolve) {
  for (int lower = 0; lower <= 3; ++lower)
    for (int upper = 0; upper <= 3; ++upper) {
      SCOPED_TRACE("lower " + std::to_string(lower) + " upper " + std::to_string(upper));
      test::Rng rng(static_cast<std::uint64_t>(17 + lower * 5 + upper));
      const std::size_t n = 23;
      BandedMatrix a(n, lower, upper);
      Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
      for (std::size_t i = 0; i < n; ++i) {
        double row = 0;
        for (std::size_t j = 0; j < n; ++j)
          if (a.in_band(i, j) && i != j) {
            a.at(i, j) = dense(i, j) = rng.uniform(-1, 1);
            row += std::abs(dense(i, j));
          }
        a.at(i, i) = dense(i, i) = row + rng.uniform(0.5, 1);
      }
      Eigen::MatrixXd rhs(n, 3);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) rhs(i, c) = rng.uniform(-5, 5);
      const Eigen::MatrixXd expect = dense.partialPivLu().solve(rhs);
      const Eigen::MatrixXd x = solve_banded(a, rhs);
      EXPECT_LT((x - expect).cwiseAbs().maxCoeff(), 1e-10);
    }
}

TEST(SplineLinear, BreakdownIsNaNAndBadSizesThrow) {
  // [[1, 2], [2, 1]] is symmetric but indefinite.
  const std::vector<double> x = solve_spd_tridiagonal({1, 1}, {2}, {1, 1});
  ASSERT_EQ(x.size(), 2u);
  EXPECT_TRUE(std::isnan(x[0]) && std::isnan(x[1]));
  const std::vector<double> y = solve_tridiagonal({0, 1}, {0, 1}, {1, 0}, {1, 1});  // zero first pivot
  EXPECT_TRUE(std::isnan(y[0]));
  EXPECT_TRUE(solve_tridiagonal({}, {}, {}, {}).empty());
  EXPECT_NE(error_of([] { solve_tridiagonal({0}, {1, 2}, {0, 0}, {1, 1}); }).find("sizes differ"), std::string::npos);
  EXPECT_NE(error_of([] { solve_spd_tridiagonal({1, 2}, {}, {1, 1}); }).find("off=0"), std::string::npos);
  EXPECT_NE(error_of([] { solve_banded(BandedMatrix(2, 1, 1), Eigen::MatrixXd::Zero(3, 1)); }).find("rows"),
            std::string::npos);
}

// ------------------------------------------------------------------------------------------
// B-spline evaluation

BSplineCurve random_curve(int degree, std::size_t control, std::uint64_t seed) {
  BSplineCurve c;
  c.degree = degree;
  c.control = random_points(control, seed);
  c.knots.assign(control + degree + 1, 0.0);
  test::Rng rng(seed + 1);
  const std::size_t inner = control - degree - 1;
  std::vector<double> k(inner);
  for (auto& v : k) v = rng.uniform(0, 1);
  std::sort(k.begin(), k.end());
  for (std::size_t i = 0; i <= static_cast<std::size_t>(degree); ++i) c.knots[control + i] = 1.0;
  for (std::size_t i = 0; i < inner; ++i) c.knots[degree + 1 + i] = k[i];
  return c;
}

TEST(SplineBSpline, DeBoorEqualsTheBasisSumAndDerivativesEqualFiniteDifferences) {
  for (int p = 1; p <= 5; ++p) {
    const BSplineCurve c = random_curve(p, 9, static_cast<std::uint64_t>(p));
    ASSERT_NO_THROW(validate(c, "test"));
    for (int i = 0; i <= 50; ++i) {
      const double u = i / 50.0;
      const std::size_t s = find_span(c, u);
      double basis[kMaxSplineDegree + 1];
      basis_functions(c.knots, p, s, u, basis);
      Vec3d sum = Vec3d::Zero();
      double partition = 0;
      for (int j = 0; j <= p; ++j) {
        sum += basis[j] * c.control[s - p + j];
        partition += basis[j];
      }
      EXPECT_NEAR(partition, 1.0, 1e-12);
      EXPECT_LT((evaluate(c, u) - sum).norm(), 1e-12);
      const std::vector<Vec3d> d = derivatives(c, u, 2);
      EXPECT_LT((d[0] - sum).norm(), 1e-12);
      const double h = 1e-6;
      if (u > 0.01 && u < 0.99) {
        // Away from knots, central differences are accurate.
        bool near_knot = false;
        for (double k : c.knots) near_knot = near_knot || std::abs(k - u) < 2 * h;
        if (near_knot) continue;
        const Vec3d fd = (evaluate(c, u + h) - evaluate(c, u - h)) / (2 * h);
        EXPECT_LT((d[1] - fd).norm(), 1e-5 * (1 + fd.norm()));
        EXPECT_LT((tangent(c, u) - d[1]).norm(), 1e-12);
      }
    }
    // Clamped: the ends are the end control points.
    EXPECT_LT((evaluate(c, 0) - c.control.front()).norm(), 1e-14);
    EXPECT_LT((evaluate(c, 1) - c.control.back()).norm(), 1e-14);
    EXPECT_EQ(derivatives(c, 0.5, p + 2)[static_cast<std::size_t>(p + 1)], Vec3d::Zero());
  }
}

TEST(SplineBSpline, ValidateNamesTheProblem) {
  BSplineCurve c = random_curve(3, 6, 3);
  c.degree = 0;
  EXPECT_NE(error_of([&] { validate(c, "f"); }).find("f: curve.degree=0"), std::string::npos);
  c = random_curve(3, 6, 3);
  c.knots.pop_back();
  EXPECT_NE(error_of([&] { validate(c, "f"); }).find("knots"), std::string::npos);
  c = random_curve(3, 6, 3);
  c.control[2].x() = kNaN;
  EXPECT_NE(error_of([&] { validate(c, "f"); }).find("curve.control[2]"), std::string::npos);
  c = random_curve(3, 6, 3);
  std::swap(c.knots[4], c.knots[5]);
  if (c.knots[4] != c.knots[5]) {
    EXPECT_NE(error_of([&] { validate(c, "f"); }).find("smaller"), std::string::npos);
  }
}

// ------------------------------------------------------------------------------------------
// Global interpolation (A9.1)

TEST(SplineInterpolate, PassesThroughEveryPointAtItsParameter) {
  for (int degree = 1; degree <= 5; ++degree)
    for (std::size_t n : {2u, 3u, 4u, 5u, 7u, 12u, 40u}) {
      SCOPED_TRACE("degree " + std::to_string(degree) + " points " + std::to_string(n));
      const std::vector<Vec3d> pts = random_points(n, n * 31 + static_cast<std::size_t>(degree));
      const CurveInterpolation ci = interpolate_curve(pts, degree);
      EXPECT_EQ(ci.curve.degree, std::min<int>(degree, static_cast<int>(n) - 1));
      ASSERT_EQ(ci.params.size(), n);
      EXPECT_EQ(ci.params.front(), 0.0);
      EXPECT_EQ(ci.params.back(), 1.0);
      ASSERT_NO_THROW(validate(ci.curve, "test"));
      for (std::size_t k = 0; k < n; ++k) EXPECT_LT((evaluate(ci.curve, ci.params[k]) - pts[k]).norm(), 1e-10);
    }
}

TEST(SplineInterpolate, DegreeIsReducedForFewPoints) {
  const CurveInterpolation two = interpolate_curve({Vec3d(0, 0, 0), Vec3d(2, 0, 0)});
  EXPECT_EQ(two.curve.degree, 1);
  EXPECT_LT((evaluate(two.curve, 0.25) - Vec3d(0.5, 0, 0)).norm(), 1e-15);
  const CurveInterpolation three = interpolate_curve({Vec3d(0, 0, 0), Vec3d(1, 1, 0), Vec3d(2, 0, 0)});
  EXPECT_EQ(three.curve.degree, 2);
  EXPECT_EQ(interpolate_curve(random_points(4, 9)).curve.degree, 3);
}

TEST(SplineInterpolate, ReproducesAStraightLineExactly) {
  // Collinear points at uneven spacing: chord-length parameters make the data linear in u, and
  // the spline space contains that line, so the interpolant is the line itself.
  const Vec3d a(1, 2, 3), d = Vec3d(1, -2, 0.5).normalized();
  const std::vector<double> s{0, 0.3, 0.5, 1.7, 2.0, 3.1, 5.0};
  std::vector<Vec3d> pts;
  for (double v : s) pts.push_back(a + v * d);
  const CurveInterpolation ci = interpolate_curve(pts, 3);
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0;
    EXPECT_LT((evaluate(ci.curve, u) - (a + 5.0 * u * d)).norm(), 1e-12);
  }
}

TEST(SplineInterpolate, ApproximatesACircleClosely) {
  const int n = 17;  // 16 chords over the full circle
  std::vector<Vec3d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / (n - 1);
    pts.emplace_back(std::cos(a), std::sin(a), 0);
  }
  pts.back() = Vec3d(1, 0, 1e-9);  // closed curves are not supported: keep the last point distinct
  const CurveInterpolation ci = interpolate_curve(pts, 3);
  double worst = 0, worst_z = 0;
  // Away from the two free ends (natural end conditions are not periodic ones).
  for (int i = 0; i <= 1000; ++i) {
    const double u = 0.15 + 0.7 * i / 1000.0;
    const Vec3d c = evaluate(ci.curve, u);
    worst = std::max(worst, std::abs(c.head<2>().norm() - 1));
    worst_z = std::max(worst_z, std::abs(c.z()));
  }
  EXPECT_LT(worst, 2e-4);
  EXPECT_LT(worst_z, 1e-8);
}

TEST(SplineInterpolate, DirectionsAreUnitAndReachedAtTheParameters) {
  const std::vector<Vec3d> dirs{Vec3d(0, 0, -2), Vec3d(0.3, 0, -1), Vec3d(0.1, 0.5, -1), Vec3d(0, 0, -5),
                                Vec3d(-1, 0, -1)};
  const std::vector<double> params{0, 0.1, 0.45, 0.8, 1.0};
  const BSplineCurve c = interpolate_directions(dirs, params, 3);
  for (std::size_t k = 0; k < dirs.size(); ++k)
    EXPECT_LT((evaluate_direction(c, params[k]) - dirs[k].normalized()).norm(), 1e-12);
  for (int i = 0; i <= 20; ++i) EXPECT_NEAR(evaluate_direction(c, i / 20.0).norm(), 1.0, 1e-12);
  // Equal consecutive directions are fine (the parameters come from the positions).
  EXPECT_NO_THROW(interpolate_directions({Vec3d(0, 0, 1), Vec3d(0, 0, 1)}, {0, 1}));
  EXPECT_NE(error_of([] { interpolate_directions({Vec3d(0, 0, 1), Vec3d::Zero()}, {0, 1}); })
                .find("directions[1] is zero"),
            std::string::npos);
}

TEST(SplineInterpolate, BadInputThrowsNamingTheArgument) {
  EXPECT_NE(error_of([] { interpolate_curve({Vec3d(1, 2, 3)}); }).find("1 points, needs at least 2"),
            std::string::npos);
  EXPECT_NE(error_of([] { interpolate_curve({Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(1, 0, 0)}); })
                .find("points[2] repeats points[1]"),
            std::string::npos);
  EXPECT_NE(error_of([] { interpolate_curve({Vec3d(0, 0, 0), Vec3d(kNaN, 0, 0)}); }).find("points[1] is not finite"),
            std::string::npos);
  EXPECT_NE(error_of([] { interpolate_curve({Vec3d(0, 0, 0), Vec3d(1, 0, 0)}, 0); }).find("degree=0"),
            std::string::npos);
  EXPECT_NE(error_of([] { interpolate_curve({Vec3d(0, 0, 0), Vec3d(1, 0, 0)}, {0.0, 0.0}); }).find("params[1]"),
            std::string::npos);
  EXPECT_NE(error_of([] { averaged_knots({0, 0.5, 1}, 3); }).find("degree + 1"), std::string::npos);
  EXPECT_NE(error_of([] { chord_length_parameters({}); }).find("0 points"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Least squares with end points interpolated (A9.7)

TEST(SplineFit, EndPointsAreExactAndErrorsAreReported) {
  // Noisy samples of a helix.
  test::Rng rng(5);
  std::vector<Vec3d> pts;
  for (int i = 0; i < 200; ++i) {
    const double a = 4 * M_PI * i / 199.0;
    pts.emplace_back(std::cos(a) + rng.uniform(-0.01, 0.01), std::sin(a) + rng.uniform(-0.01, 0.01), 0.2 * a);
  }
  for (std::size_t control : {2u, 4u, 5u, 12u, 30u, 199u}) {
    SCOPED_TRACE("control " + std::to_string(control));
    const CurveFit fit = fit_curve(pts, control, 3);
    ASSERT_EQ(fit.curve.control.size(), control);
    EXPECT_EQ(fit.curve.degree, std::min<int>(3, static_cast<int>(control) - 1));
    EXPECT_EQ(evaluate(fit.curve, fit.curve.start()), pts.front());
    EXPECT_LT((evaluate(fit.curve, fit.curve.end()) - pts.back()).norm(), 1e-14);
    EXPECT_LE(fit.rms_error, fit.max_error);
    if (control >= 30) {
      EXPECT_LT(fit.max_error, 0.03);  // noise 0.01 per coordinate
    }
  }
}

TEST(SplineFit, ReproducesAPolynomialCurveAndReducesToInterpolation) {
  // A cubic polynomial curve lies in every cubic spline space: the fit is exact at any size.
  std::vector<Vec3d> pts;
  std::vector<double> params;
  for (int i = 0; i <= 30; ++i) {
    const double u = std::pow(i / 30.0, 1.3);
    params.push_back(u);
    pts.emplace_back(u, 2 * u * u - u, u * u * u - 0.5 * u);
  }
  for (std::size_t control : {4u, 7u, 15u}) {
    const CurveFit fit = fit_curve(pts, params, control, 3);
    EXPECT_LT(fit.max_error, 1e-12) << "control " << control;
  }
  // control points == data points: the interpolant of A9.1, bit for bit.
  const std::vector<Vec3d> few = random_points(8, 77);
  const CurveFit fit = fit_curve(few, few.size(), 3);
  const CurveInterpolation ci = interpolate_curve(few, 3);
  EXPECT_EQ(fit.curve.knots, ci.curve.knots);
  ASSERT_EQ(fit.curve.control.size(), ci.curve.control.size());
  for (std::size_t i = 0; i < few.size(); ++i) EXPECT_EQ(fit.curve.control[i], ci.curve.control[i]);
  EXPECT_LT(fit.max_error, 1e-10);
}

TEST(SplineFit, BadInputThrows) {
  const std::vector<Vec3d> pts = random_points(10, 3);
  EXPECT_NE(error_of([&] { fit_curve(pts, 11); }).find("control_points=11"), std::string::npos);
  EXPECT_NE(error_of([&] { fit_curve(pts, 1); }).find("control_points=1"), std::string::npos);
  EXPECT_NE(error_of([&] { fit_curve(pts, 4, 0); }).find("degree=0"), std::string::npos);
  EXPECT_NE(error_of([] { fit_curve({Vec3d::Zero()}, 2); }).find("needs at least 2"), std::string::npos);
  std::vector<Vec3d> rep = pts;
  rep[4] = rep[3];
  EXPECT_NE(error_of([&] { fit_curve(rep, 4); }).find("points[4] repeats points[3]"), std::string::npos);
  std::vector<Vec3d> nan = pts;
  nan[6].y() = kNaN;
  EXPECT_NE(error_of([&] { fit_curve(nan, 4); }).find("points[6]"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Adaptive discretisation

// Largest distance from dense samples of the curve to the polyline piece of their parameter.
double chord_error(const BSplineCurve& c, const CurveDiscretisation& d, int per_piece = 64) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < d.params.size(); ++k)
    for (int i = 1; i < per_piece; ++i) {
      const double u = d.params[k] + (d.params[k + 1] - d.params[k]) * i / per_piece;
      worst = std::max(worst, distance_to_segment(evaluate(c, u), d.points[k], d.points[k + 1]));
    }
  return worst;
}

TEST(SplineDiscretise, ChordErrorIsBelowTheToleranceAgainstDenseSampling) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const BSplineCurve c = interpolate_curve(random_points(12, seed * 101), 3).curve;
    for (double tol : {1e-2, 1e-3, 1e-4}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " tol " + std::to_string(tol));
      DiscretiseOptions o;
      o.tolerance = tol;
      const CurveDiscretisation d = discretise(c, o);
      EXPECT_FALSE(d.capped);
      EXPECT_EQ(d.params.front(), c.start());
      EXPECT_EQ(d.params.back(), c.end());
      for (std::size_t k = 0; k < d.params.size(); ++k) EXPECT_LT((evaluate(c, d.params[k]) - d.points[k]).norm(), 1e-14);
      EXPECT_LE(chord_error(c, d), tol);
    }
  }
}

TEST(SplineDiscretise, SegmentLengthAndBreakpointsAreHonoured) {
  const CurveInterpolation ci = interpolate_curve(random_points(6, 4), 3);
  DiscretiseOptions o;
  o.tolerance = 1;  // only the length limit matters
  o.max_turn_deg = 180;
  o.max_segment_length = 0.05;
  const CurveDiscretisation d = discretise(ci.curve, o, ci.params);
  for (std::size_t k = 0; k + 1 < d.points.size(); ++k) EXPECT_LE((d.points[k + 1] - d.points[k]).norm(), 0.05);
  for (double u : ci.params) EXPECT_NE(std::find(d.params.begin(), d.params.end(), u), d.params.end()) << u;
  for (std::size_t k = 0; k + 1 < d.params.size(); ++k) EXPECT_LT(d.params[k], d.params[k + 1]);
}

TEST(SplineDiscretise, KeepsALoopEvenWithAHugeTolerance) {
  // The nodal cubic x = t^2 - 1, y = t (t^2 - 1) has a loop for t in [-1, 1].
  std::vector<Vec3d> pts;
  for (int i = 0; i <= 8; ++i) {
    const double t = -1.5 + 3.0 * i / 8;
    pts.emplace_back(t * t - 1, t * (t * t - 1), 0);
  }
  const BSplineCurve c = interpolate_curve(pts, 3).curve;
  DiscretiseOptions o;
  o.tolerance = 10;  // larger than the whole curve
  const CurveDiscretisation d = discretise(c, o);
  // The polyline must still cross itself: some two non-adjacent segments intersect.
  const auto cross = [](const Vec3d& a, const Vec3d& b, const Vec3d& p, const Vec3d& q) {
    const auto orient = [](const Vec3d& u, const Vec3d& v, const Vec3d& w) {
      return (v.x() - u.x()) * (w.y() - u.y()) - (v.y() - u.y()) * (w.x() - u.x());
    };
    return orient(a, b, p) * orient(a, b, q) < 0 && orient(p, q, a) * orient(p, q, b) < 0;
  };
  bool crosses = false;
  for (std::size_t i = 0; i + 1 < d.points.size(); ++i)
    for (std::size_t j = i + 2; j + 1 < d.points.size(); ++j)
      crosses = crosses || cross(d.points[i], d.points[i + 1], d.points[j], d.points[j + 1]);
  EXPECT_TRUE(crosses) << d.points.size() << " points";
}

TEST(SplineDiscretise, FindsACuspInsideAPiece) {
  // The cubic Bezier (0,0) (1,1) (0,1) (1,0) has a cusp at u = 1/2, C = (1/2, 3/4), C' = 0.
  BSplineCurve c;
  c.degree = 3;
  c.knots = {0, 0, 0, 0, 1, 1, 1, 1};
  c.control = {Vec3d(0, 0, 0), Vec3d(1, 1, 0), Vec3d(0, 1, 0), Vec3d(1, 0, 0)};
  DiscretiseOptions o;
  o.tolerance = 1e-3;
  o.initial_pieces = 3;  // so that u = 1/2 is not an initial node
  const CurveDiscretisation d = discretise(c, o);
  double nearest = 1e9;
  for (const Vec3d& p : d.points) nearest = std::min(nearest, (p - Vec3d(0.5, 0.75, 0)).norm());
  EXPECT_LT(nearest, o.tolerance);
  EXPECT_LE(chord_error(c, d), o.tolerance);
}

TEST(SplineDiscretise, CapsAndBadOptions) {
  const BSplineCurve c = interpolate_curve(random_points(10, 8), 3).curve;
  DiscretiseOptions o;
  o.tolerance = 1e-9;
  o.max_points = 50;
  const CurveDiscretisation d = discretise(c, o);
  EXPECT_TRUE(d.capped);
  EXPECT_LE(d.points.size(), 50u);
  o = {};
  o.max_depth = 0;
  o.tolerance = 1e-6;
  EXPECT_TRUE(discretise(c, o).capped);
  o = {};
  o.tolerance = 0;
  EXPECT_NE(error_of([&] { discretise(c, o); }).find("options.tolerance=0"), std::string::npos);
  o = {};
  o.max_turn_deg = 0;
  EXPECT_NE(error_of([&] { discretise(c, o); }).find("max_turn_deg"), std::string::npos);
  o = {};
  o.initial_pieces = 0;
  EXPECT_NE(error_of([&] { discretise(c, o); }).find("initial_pieces"), std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
