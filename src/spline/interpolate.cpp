// Global curve interpolation, P&T A9.1 (see spline/interpolate.h).
#include <cloudcurves/spline/interpolate.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/spline/linear.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves {

namespace {

std::string idx(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

void check_degree(int degree, const char* function) {
  if (degree < 1 || degree > kMaxSplineDegree)
    throw Error(std::string(function) + ": degree=" + std::to_string(degree) + " must be in 1.." +
                std::to_string(kMaxSplineDegree));
}

void check_params(const std::vector<double>& params, const char* function) {
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) throw Error(std::string(function) + ": " + idx("params", i) + " is not finite");
    if (i > 0 && !(params[i] > params[i - 1]))
      throw Error(std::string(function) + ": " + idx("params", i) + "=" + format_number(params[i]) +
                  " does not increase (parameters must be strictly increasing)");
  }
}

}  // namespace

std::vector<double> chord_length_parameters(const std::vector<Vec3d>& points, const char* function) {
  const std::size_t n = points.size();
  if (n < 2) throw Error(std::string(function) + ": " + std::to_string(n) + " points, needs at least 2");
  std::vector<double> u(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) throw Error(std::string(function) + ": " + idx("points", i) + " is not finite");
    if (i > 0) {
      const double chord = (points[i] - points[i - 1]).norm();
      if (!(chord > 0))
        throw Error(std::string(function) + ": " + idx("points", i) + " repeats " + idx("points", i - 1) +
                    " (zero chord)");
      u[i] = u[i - 1] + chord;
    }
  }
  const double total = u.back();
  for (std::size_t i = 1; i + 1 < n; ++i) u[i] /= total;
  u.back() = 1.0;
  // A chord below the rounding of the running sum would still repeat a parameter.
  for (std::size_t i = 1; i < n; ++i)
    if (!(u[i] > u[i - 1]))
      throw Error(std::string(function) + ": " + idx("points", i) + " is too close to " + idx("points", i - 1) +
                  " for its parameter to differ (relative chord below 1e-16)");
  return u;
}

std::vector<double> averaged_knots(const std::vector<double>& params, int degree) {
  check_degree(degree, "averaged_knots");
  check_params(params, "averaged_knots");
  if (params.size() < static_cast<std::size_t>(degree) + 1)
    throw Error("averaged_knots: " + std::to_string(params.size()) + " parameters for degree " +
                std::to_string(degree) + ", needs at least degree + 1");
  const std::size_t p = static_cast<std::size_t>(degree), n = params.size() - 1;
  std::vector<double> U(n + p + 2);
  for (std::size_t j = 0; j <= p; ++j) {
    U[j] = params.front();
    U[n + 1 + j] = params.back();
  }
  for (std::size_t j = 1; j + p <= n; ++j) {
    double sum = 0;
    for (std::size_t i = j; i < j + p; ++i) sum += params[i];
    U[j + p] = sum / static_cast<double>(p);
  }
  return U;
}

namespace {

BSplineCurve interpolate_unchecked(const std::vector<Vec3d>& points, const std::vector<double>& params, int degree) {
  const std::size_t n = points.size() - 1;
  const int p = std::min<int>(degree, static_cast<int>(n));
  BSplineCurve curve;
  curve.degree = p;
  curve.knots = averaged_knots(params, p);
  // Collocation matrix N(k, i) = N_{i,p}(u_k): row k is non-zero in columns s-p..s of its span s;
  // with averaged knots the span of u_k is near k, so the band is at most p wide on each side.
  BandedMatrix a(n + 1, p, p);
  Eigen::MatrixXd rhs(static_cast<Eigen::Index>(n + 1), 3);
  double basis[kMaxSplineDegree + 1];
  curve.control.assign(n + 1, Vec3d::Zero());  // find_span needs the sizes only
  for (std::size_t k = 0; k <= n; ++k) {
    const std::size_t s = find_span(curve, params[k]);
    basis_functions(curve.knots, p, s, params[k], basis);
    for (int j = 0; j <= p; ++j) {
      const std::size_t col = s - static_cast<std::size_t>(p) + static_cast<std::size_t>(j);
      if (basis[j] == 0) continue;
      if (!a.in_band(k, col))
        throw Error("interpolate_curve: params give a collocation matrix outside the band (row " +
                    std::to_string(k) + ", column " + std::to_string(col) + ")");
      a.at(k, col) = basis[j];
    }
    rhs.row(static_cast<Eigen::Index>(k)) = points[k].transpose();
  }
  const Eigen::MatrixXd x = solve_banded(std::move(a), rhs);
  if (!x.allFinite())
    throw Error("interpolate_curve: the collocation system is singular for these parameters");
  for (std::size_t i = 0; i <= n; ++i) curve.control[i] = x.row(static_cast<Eigen::Index>(i)).transpose();
  return curve;
}

}  // namespace

CurveInterpolation interpolate_curve(const std::vector<Vec3d>& points, int degree) {
  check_degree(degree, "interpolate_curve");
  CurveInterpolation out;
  out.params = chord_length_parameters(points, "interpolate_curve");
  out.curve = interpolate_unchecked(points, out.params, degree);
  return out;
}

BSplineCurve interpolate_curve(const std::vector<Vec3d>& points, const std::vector<double>& params, int degree) {
  check_degree(degree, "interpolate_curve");
  if (points.size() < 2)
    throw Error("interpolate_curve: " + std::to_string(points.size()) + " points, needs at least 2");
  if (params.size() != points.size())
    throw Error("interpolate_curve: " + std::to_string(params.size()) + " params for " +
                std::to_string(points.size()) + " points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw Error("interpolate_curve: " + idx("points", i) + " is not finite");
    if (i > 0 && points[i] == points[i - 1])
      throw Error("interpolate_curve: " + idx("points", i) + " repeats " + idx("points", i - 1) + " (zero chord)");
  }
  check_params(params, "interpolate_curve");
  return interpolate_unchecked(points, params, degree);
}

BSplineCurve interpolate_directions(const std::vector<Vec3d>& directions, const std::vector<double>& params,
                                    int degree) {
  check_degree(degree, "interpolate_directions");
  if (directions.size() < 2)
    throw Error("interpolate_directions: " + std::to_string(directions.size()) + " directions, needs at least 2");
  if (params.size() != directions.size())
    throw Error("interpolate_directions: " + std::to_string(params.size()) + " params for " +
                std::to_string(directions.size()) + " directions");
  check_params(params, "interpolate_directions");
  std::vector<Vec3d> unit(directions.size());
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const double norm = directions[i].norm();
    if (!directions[i].allFinite() || !(norm > 0) || !std::isfinite(norm))
      throw Error("interpolate_directions: " + idx("directions", i) + " is zero or not finite");
    unit[i] = directions[i] / norm;
  }
  // Equal consecutive directions are fine here: the parameters come from the positions.
  return interpolate_unchecked(unit, params, degree);
}

}  // namespace cloudcurves
