#pragma once
// Small direct solvers for the systems of curve fitting and smooth projection: tridiagonal
// (Thomas; LDL^T when symmetric positive definite) and banded without pivoting (global
// interpolation and least-squares fitting, Piegl & Tiller, The NURBS Book, 9.2.1 and 9.4.1).
// O(n) and O(n b^2). None of them pivots: they are meant for diagonally dominant, symmetric
// positive definite or totally positive matrices (B-spline collocation), where that is stable.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace cloudcurves {

// Solves A x = rhs for the n x n tridiagonal A with sub[i] = A(i, i-1) (i >= 1; sub[0] ignored),
// diag[i] = A(i, i) and super[i] = A(i, i+1) (i < n-1; super[n-1] ignored), by the Thomas
// algorithm. Throws Error when the four sizes differ. A pivot that vanishes or is not finite is a
// numerical failure: the result is then all NaN. n = 0 gives an empty result.
std::vector<double> solve_tridiagonal(const std::vector<double>& sub, const std::vector<double>& diag,
                                      const std::vector<double>& super, const std::vector<double>& rhs);

// Solves A x = rhs for the symmetric tridiagonal A with diag[i] = A(i, i) and off[i] = A(i, i+1) =
// A(i+1, i) (off has n-1 entries) by A = L D L^T. Throws Error for inconsistent sizes. All NaN when
// A is not positive definite (a pivot of D is not > 0) or a value is not finite.
std::vector<double> solve_spd_tridiagonal(const std::vector<double>& diag, const std::vector<double>& off,
                                          const std::vector<double>& rhs);

// An n x n band matrix: entries (i, j) with i - lower <= j <= i + upper; the others are zero.
struct BandedMatrix {
  std::size_t n = 0;
  int lower = 0, upper = 0;   // bandwidths below and above the diagonal
  std::vector<double> data;   // row-major band: row i holds columns i-lower .. i+upper

  BandedMatrix() = default;
  BandedMatrix(std::size_t n_, int lower_, int upper_)
      : n(n_), lower(lower_), upper(upper_), data(n_ * static_cast<std::size_t>(lower_ + upper_ + 1), 0.0) {}
  // Entry (i, j), which must lie inside the band (not checked).
  double& at(std::size_t i, std::size_t j) { return data[i * width() + (j + lower - i)]; }
  double at(std::size_t i, std::size_t j) const { return data[i * width() + (j + lower - i)]; }
  bool in_band(std::size_t i, std::size_t j) const {
    return j + lower >= i && j <= i + static_cast<std::size_t>(upper);
  }
  std::size_t width() const { return static_cast<std::size_t>(lower + upper + 1); }
};

// Solves A X = rhs (rhs: n x k, any k) by Gaussian elimination without pivoting inside the band.
// Throws Error for a negative bandwidth or rhs.rows() != n. All NaN when a pivot vanishes or is
// not finite.
Eigen::MatrixXd solve_banded(BandedMatrix a, const Eigen::MatrixXd& rhs);

}  // namespace cloudcurves
