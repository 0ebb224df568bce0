// B-spline curve evaluation (see spline/bspline.h).
#include <cloudcurves/spline/bspline.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace cloudcurves {

namespace {
constexpr int kMaxOrder = kMaxSplineDegree + 1;

std::string fn_prefix(const char* function) { return std::string(function) + ": "; }
}  // namespace

void validate(const BSplineCurve& curve, const char* function) {
  const int p = curve.degree;
  if (p < 1 || p > kMaxSplineDegree)
    throw Error(fn_prefix(function) + "curve.degree=" + std::to_string(p) + " must be in 1.." +
                std::to_string(kMaxSplineDegree));
  const std::size_t n = curve.control.size();
  if (n < static_cast<std::size_t>(p) + 1)
    throw Error(fn_prefix(function) + "curve has " + std::to_string(n) + " control points, degree " +
                std::to_string(p) + " needs at least " + std::to_string(p + 1));
  if (curve.knots.size() != n + static_cast<std::size_t>(p) + 1)
    throw Error(fn_prefix(function) + "curve has " + std::to_string(curve.knots.size()) + " knots, needs control + degree + 1 = " +
                std::to_string(n + p + 1));
  for (std::size_t i = 0; i < curve.knots.size(); ++i) {
    if (!std::isfinite(curve.knots[i]))
      throw Error(fn_prefix(function) + "curve.knots[" + std::to_string(i) + "] is not finite");
    if (i > 0 && curve.knots[i] < curve.knots[i - 1])
      throw Error(fn_prefix(function) + "curve.knots[" + std::to_string(i) + "]=" + format_number(curve.knots[i]) +
                  " is smaller than the knot before it");
  }
  if (!(curve.end() > curve.start())) throw Error(fn_prefix(function) + "curve has an empty parameter domain");
  for (std::size_t i = 0; i < n; ++i)
    if (!curve.control[i].allFinite())
      throw Error(fn_prefix(function) + "curve.control[" + std::to_string(i) + "] is not finite");
}

std::size_t find_span(const BSplineCurve& curve, double u) {
  const auto& U = curve.knots;
  const std::size_t p = static_cast<std::size_t>(curve.degree);
  const std::size_t n = curve.control.size() - 1;
  if (!(u > U[p])) u = U[p];  // also maps NaN to the start
  if (u >= U[n + 1]) {
    // The last non-empty span: U[s] < U[s+1] = end.
    std::size_t s = n;
    while (s > p && U[s] >= U[n + 1]) --s;
    return s;
  }
  // Binary search for U[s] <= u < U[s+1] among s = p..n.
  const auto it = std::upper_bound(U.begin() + static_cast<std::ptrdiff_t>(p), U.begin() + static_cast<std::ptrdiff_t>(n + 1), u);
  return static_cast<std::size_t>(it - U.begin()) - 1;
}

void basis_functions(const std::vector<double>& knots, int degree, std::size_t span, double u, double* out) {
  std::array<double, kMaxOrder> left{}, right{};
  out[0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double temp = out[r] / (right[r + 1] + left[j - r]);
      out[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    out[j] = saved;
  }
}

Vec3d evaluate(const BSplineCurve& curve, double u) {
  const int p = curve.degree;
  const std::size_t s = find_span(curve, u);
  u = std::clamp(u, curve.start(), curve.end());
  if (std::isnan(u)) u = curve.start();
  const auto& U = curve.knots;
  // de Boor: d_j = P_{s-p+j}, then p rounds of affine combinations.
  std::array<Vec3d, kMaxOrder> d;
  for (int j = 0; j <= p; ++j) d[j] = curve.control[s - p + j];
  for (int r = 1; r <= p; ++r) {
    for (int j = p; j >= r; --j) {
      const std::size_t i = s - p + j;
      const double denom = U[i + p - r + 1] - U[i];
      const double alpha = denom > 0 ? (u - U[i]) / denom : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[p];
}

namespace {

// Derivatives of the basis functions of span s up to order n (P&T A2.3): ders[k][j] is the k-th
// derivative of N_{s-p+j, p}.
void basis_derivatives(const std::vector<double>& U, int p, std::size_t s, double u, int n,
                       std::array<std::array<double, kMaxOrder>, kMaxOrder>& ders) {
  std::array<std::array<double, kMaxOrder>, kMaxOrder> ndu{}, a{};
  std::array<double, kMaxOrder> left{}, right{};
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - U[s + 1 - j];
    right[j] = U[s + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  int factor = p;
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= factor;
    factor *= (p - k);
  }
}

}  // namespace

void basis_derivatives(const std::vector<double>& knots, int degree, std::size_t span, double u, int order,
                       double* out) {
  std::array<std::array<double, kMaxOrder>, kMaxOrder> ders{};
  basis_derivatives(knots, degree, span, u, order, ders);
  for (int k = 0; k <= order; ++k)
    for (int j = 0; j <= degree; ++j) out[k * (degree + 1) + j] = ders[k][j];
}

namespace {

void curve_derivatives(const BSplineCurve& curve, double u, int order, Vec3d* out) {
  const int p = curve.degree;
  const int du = std::min(order, p);
  for (int k = p + 1; k <= order; ++k) out[k] = Vec3d::Zero();
  const std::size_t s = find_span(curve, u);
  u = std::clamp(u, curve.start(), curve.end());
  if (std::isnan(u)) u = curve.start();
  std::array<std::array<double, kMaxOrder>, kMaxOrder> ders{};
  basis_derivatives(curve.knots, p, s, u, du, ders);
  for (int k = 0; k <= du; ++k) {
    Vec3d c = Vec3d::Zero();
    for (int j = 0; j <= p; ++j) c += ders[k][j] * curve.control[s - p + j];
    out[k] = c;
  }
}

}  // namespace

std::vector<Vec3d> derivatives(const BSplineCurve& curve, double u, int order) {
  if (order < 0) throw Error("derivatives: order=" + std::to_string(order) + " must not be negative");
  std::vector<Vec3d> out(static_cast<std::size_t>(order) + 1);
  curve_derivatives(curve, u, order, out.data());
  return out;
}

Vec3d tangent(const BSplineCurve& curve, double u) {
  std::array<Vec3d, 2> out;
  curve_derivatives(curve, u, 1, out.data());
  return out[1];
}

Vec3d evaluate_direction(const BSplineCurve& curve, double u) {
  const Vec3d v = evaluate(curve, u);
  const double norm = v.norm();
  if (!(norm > 1e-12)) return Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return v / norm;
}

}  // namespace cloudcurves
