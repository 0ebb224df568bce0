// Tridiagonal and banded direct solvers (see spline/linear.h).
#include <cloudcurves/spline/linear.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cloudcurves {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> all_nan(std::size_t n) { return std::vector<double>(n, kNaN); }
}  // namespace

std::vector<double> solve_tridiagonal(const std::vector<double>& sub, const std::vector<double>& diag,
                                      const std::vector<double>& super, const std::vector<double>& rhs) {
  const std::size_t n = diag.size();
  if (sub.size() != n || super.size() != n || rhs.size() != n)
    throw Error("solve_tridiagonal: sizes differ: sub=" + std::to_string(sub.size()) + " diag=" +
                std::to_string(n) + " super=" + std::to_string(super.size()) + " rhs=" + std::to_string(rhs.size()));
  if (n == 0) return {};
  std::vector<double> c(n), x(n);
  double pivot = diag[0];
  if (!(pivot != 0) || !std::isfinite(pivot)) return all_nan(n);
  c[0] = super[0] / pivot;
  x[0] = rhs[0] / pivot;
  for (std::size_t i = 1; i < n; ++i) {
    pivot = diag[i] - sub[i] * c[i - 1];
    if (!(pivot != 0) || !std::isfinite(pivot)) return all_nan(n);
    c[i] = i + 1 < n ? super[i] / pivot : 0.0;
    x[i] = (rhs[i] - sub[i] * x[i - 1]) / pivot;
  }
  for (std::size_t i = n - 1; i-- > 0;) x[i] -= c[i] * x[i + 1];
  for (double v : x)
    if (!std::isfinite(v)) return all_nan(n);
  return x;
}

std::vector<double> solve_spd_tridiagonal(const std::vector<double>& diag, const std::vector<double>& off,
                                          const std::vector<double>& rhs) {
  const std::size_t n = diag.size();
  if (rhs.size() != n || off.size() != (n == 0 ? 0 : n - 1))
    throw Error("solve_spd_tridiagonal: sizes differ: diag=" + std::to_string(n) + " off=" +
                std::to_string(off.size()) + " (needs diag-1) rhs=" + std::to_string(rhs.size()));
  if (n == 0) return {};
  // A = L D L^T with L unit lower bidiagonal (l[i] = L(i+1, i)).
  std::vector<double> d(n), l(n), x(rhs);
  d[0] = diag[0];
  if (!(d[0] > 0) || !std::isfinite(d[0])) return all_nan(n);
  for (std::size_t i = 1; i < n; ++i) {
    l[i - 1] = off[i - 1] / d[i - 1];
    d[i] = diag[i] - l[i - 1] * off[i - 1];
    if (!(d[i] > 0) || !std::isfinite(d[i])) return all_nan(n);
  }
  for (std::size_t i = 1; i < n; ++i) x[i] -= l[i - 1] * x[i - 1];
  for (std::size_t i = 0; i < n; ++i) x[i] /= d[i];
  for (std::size_t i = n - 1; i-- > 0;) x[i] -= l[i] * x[i + 1];
  for (double v : x)
    if (!std::isfinite(v)) return all_nan(n);
  return x;
}

Eigen::MatrixXd solve_banded(BandedMatrix a, const Eigen::MatrixXd& rhs) {
  if (a.lower < 0 || a.upper < 0)
    throw Error("solve_banded: bandwidths lower=" + std::to_string(a.lower) + " upper=" + std::to_string(a.upper) +
                " must not be negative");
  const std::size_t n = a.n;
  if (static_cast<std::size_t>(rhs.rows()) != n || a.data.size() != n * a.width())
    throw Error("solve_banded: rhs has " + std::to_string(rhs.rows()) + " rows for a matrix of size " +
                std::to_string(n));
  Eigen::MatrixXd x = rhs;
  const auto nan_result = [&] { return Eigen::MatrixXd::Constant(rhs.rows(), rhs.cols(), kNaN); };
  const std::size_t lo = static_cast<std::size_t>(a.lower), up = static_cast<std::size_t>(a.upper);
  // Forward elimination; without pivoting the fill stays inside the band.
  for (std::size_t k = 0; k < n; ++k) {
    const double pivot = a.at(k, k);
    if (!(pivot != 0) || !std::isfinite(pivot)) return nan_result();
    const std::size_t last_row = std::min(n - 1, k + lo), last_col = std::min(n - 1, k + up);
    for (std::size_t i = k + 1; i <= last_row; ++i) {
      const double factor = a.at(i, k) / pivot;
      if (factor == 0) continue;
      for (std::size_t j = k + 1; j <= last_col; ++j) a.at(i, j) -= factor * a.at(k, j);
      x.row(i) -= factor * x.row(k);
    }
  }
  for (std::size_t k = n; k-- > 0;) {
    const std::size_t last_col = std::min(n - 1, k + up);
    for (std::size_t j = k + 1; j <= last_col; ++j) x.row(k) -= a.at(k, j) * x.row(j);
    x.row(k) /= a.at(k, k);
  }
  if (!x.allFinite()) return nan_result();
  return x;
}

}  // namespace cloudcurves
