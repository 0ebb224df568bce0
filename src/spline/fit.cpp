// Least-squares approximation with end points interpolated, P&T A9.7 (see spline/fit.h).
#include <cloudcurves/spline/fit.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/spline/interpolate.h>
#include <cloudcurves/spline/linear.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves {

namespace {

void measure(CurveFit& fit, const std::vector<Vec3d>& points) {
  double max_e = 0, sum2 = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double e = (evaluate(fit.curve, fit.params[k]) - points[k]).norm();
    max_e = std::max(max_e, e);
    sum2 += e * e;
  }
  fit.max_error = max_e;
  fit.rms_error = std::sqrt(sum2 / static_cast<double>(points.size()));
}

}  // namespace

CurveFit fit_curve(const std::vector<Vec3d>& points, const std::vector<double>& params, std::size_t control_points,
                   int degree) {
  const char* fn = "fit_curve";
  if (degree < 1 || degree > kMaxSplineDegree)
    throw Error(std::string(fn) + ": degree=" + std::to_string(degree) + " must be in 1.." +
                std::to_string(kMaxSplineDegree));
  const std::size_t count = points.size();
  if (count < 2) throw Error(std::string(fn) + ": " + std::to_string(count) + " points, needs at least 2");
  if (params.size() != count)
    throw Error(std::string(fn) + ": " + std::to_string(params.size()) + " params for " + std::to_string(count) +
                " points");
  for (std::size_t k = 0; k < count; ++k) {
    if (!points[k].allFinite()) throw Error(std::string(fn) + ": points[" + std::to_string(k) + "] is not finite");
    if (!std::isfinite(params[k])) throw Error(std::string(fn) + ": params[" + std::to_string(k) + "] is not finite");
    if (k > 0 && !(params[k] > params[k - 1]))
      throw Error(std::string(fn) + ": params[" + std::to_string(k) + "]=" + std::to_string(params[k]) +
                  " does not increase (parameters must be strictly increasing)");
  }
  if (control_points < 2 || control_points > count)
    throw Error(std::string(fn) + ": control_points=" + std::to_string(control_points) + " must be in 2.." +
                std::to_string(count) + " (the number of points)");

  CurveFit fit;
  fit.params = params;
  if (control_points == count) {
    // Square case: the least-squares curve is the interpolant; use its (averaged) knots.
    fit.curve = interpolate_curve(points, params, degree);
    measure(fit, points);
    return fit;
  }

  const std::size_t m = count - 1, n = control_points - 1;
  const int p = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(degree), n));
  const std::size_t pu = static_cast<std::size_t>(p);
  BSplineCurve& curve = fit.curve;
  curve.degree = p;
  curve.knots.assign(n + pu + 2, 0.0);
  for (std::size_t j = 0; j <= pu; ++j) {
    curve.knots[j] = params.front();
    curve.knots[n + 1 + j] = params.back();
  }
  // eq. 9.68-9.69: d = (m + 1) / (n - p + 1), u_{p+j} = (1 - a) u_{i-1} + a u_i, i = int(j d).
  const double d = static_cast<double>(m + 1) / static_cast<double>(n - pu + 1);
  for (std::size_t j = 1; j + pu <= n; ++j) {
    const double jd = static_cast<double>(j) * d;
    const std::size_t i = static_cast<std::size_t>(jd);
    const double a = jd - static_cast<double>(i);
    curve.knots[pu + j] = (1 - a) * params[i - 1] + a * params[i];
  }
  curve.control.assign(n + 1, Vec3d::Zero());
  curve.control.front() = points.front();
  curve.control.back() = points.back();
  if (n == 1) {
    measure(fit, points);
    return fit;
  }

  // Normal equations for the interior control points P_1..P_n-1: (N^T N) P = N^T R with
  // R_k = Q_k - N_0(u_k) Q_0 - N_n(u_k) Q_m (k = 1..m-1). Basis functions of one parameter span
  // p + 1 consecutive columns, so N^T N has bandwidth p.
  const std::size_t unknowns = n - 1;
  BandedMatrix ntn(unknowns, p, p);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(unknowns), 3);
  double basis[kMaxSplineDegree + 1];
  for (std::size_t k = 1; k < m; ++k) {
    const std::size_t s = find_span(curve, params[k]);
    basis_functions(curve.knots, p, s, params[k], basis);
    Vec3d r = points[k];
    for (int j = 0; j <= p; ++j) {
      const std::size_t col = s - pu + static_cast<std::size_t>(j);
      if (col == 0) r -= basis[j] * points.front();
      if (col == n) r -= basis[j] * points.back();
    }
    for (int a = 0; a <= p; ++a) {
      const std::size_t ca = s - pu + static_cast<std::size_t>(a);
      if (ca == 0 || ca == n || basis[a] == 0) continue;
      rhs.row(static_cast<Eigen::Index>(ca - 1)) += basis[a] * r.transpose();
      for (int b = 0; b <= p; ++b) {
        const std::size_t cb = s - pu + static_cast<std::size_t>(b);
        if (cb == 0 || cb == n) continue;
        ntn.at(ca - 1, cb - 1) += basis[a] * basis[b];
      }
    }
  }
  const Eigen::MatrixXd x = solve_banded(std::move(ntn), rhs);
  if (!x.allFinite())
    throw Error(std::string(fn) + ": the normal equations are singular for these parameters");
  for (std::size_t i = 1; i < n; ++i) curve.control[i] = x.row(static_cast<Eigen::Index>(i - 1)).transpose();
  measure(fit, points);
  return fit;
}

CurveFit fit_curve(const std::vector<Vec3d>& points, std::size_t control_points, int degree) {
  return fit_curve(points, chord_length_parameters(points, "fit_curve"), control_points, degree);
}

}  // namespace cloudcurves
