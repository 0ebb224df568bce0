// Smooth projection, method.md A.6 (see draw/smooth_projection.h).
#include <cloudcurves/draw/smooth_projection.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/spline/linear.h>

#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves {

namespace {

// Unit directions; throws for every bad argument (naming `fn`).
std::vector<Vec3d> checked_directions(const char* fn, const std::vector<Ray>& rays, const std::vector<double>& t_star,
                                      double gamma, const std::vector<bool>& fixed, std::size_t min_nodes) {
  if (!(gamma >= 0 && gamma <= 1)) {
    std::ostringstream msg;
    msg << fn << ": gamma=" << gamma << " must be in [0, 1]";
    throw Error(msg.str());
  }
  const std::size_t K = rays.size();
  if (K < min_nodes)
    throw Error(std::string(fn) + ": " + std::to_string(K) + " nodes, needs at least " + std::to_string(min_nodes));
  if (t_star.size() != K)
    throw Error(std::string(fn) + ": t_star has " + std::to_string(t_star.size()) + " entries for " +
                std::to_string(K) + " rays");
  if (!fixed.empty() && fixed.size() != K)
    throw Error(std::string(fn) + ": fixed has " + std::to_string(fixed.size()) + " entries for " +
                std::to_string(K) + " rays");
  std::vector<Vec3d> n(K);
  for (std::size_t k = 0; k < K; ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    if (!rays[k].origin.allFinite()) throw Error(std::string(fn) + ": rays" + at + ".origin is not finite");
    const double norm = rays[k].direction.norm();
    if (!rays[k].direction.allFinite() || !(norm > 0) || !std::isfinite(norm))
      throw Error(std::string(fn) + ": rays" + at + ".direction is zero or not finite");
    if (!std::isfinite(t_star[k])) throw Error(std::string(fn) + ": t_star" + at + " is not finite");
    n[k] = rays[k].direction / norm;
  }
  return n;
}

}  // namespace

SmoothProjection smooth_projection(const std::vector<Ray>& rays, const std::vector<double>& t_star, double gamma,
                                   const std::vector<bool>& fixed) {
  const std::vector<Vec3d> n = checked_directions("smooth_projection", rays, t_star, gamma, fixed, 2);
  const std::size_t K = rays.size();

  SmoothProjection out;
  out.t = t_star;
  const auto is_fixed = [&](std::size_t k) { return k == 0 || k + 1 == K || (!fixed.empty() && fixed[k]); };
  const auto& p = [&](std::size_t k) -> const Vec3d& { return rays[k].origin; };
  const double g = gamma;
  // Each run of free nodes between fixed nodes a and b is an independent system (eq. 17): rows
  // k = a+1..b-1, ((1-g) + 2g) t_k - g (n_k-1 . n_k) t_k-1 - g (n_k . n_k+1) t_k+1
  //                = (1-g) t*_k + g c_k, fixed neighbours' terms moved to the right.
  std::vector<double> diag, off, rhs;
  std::size_t a = 0;
  while (a + 1 < K) {
    std::size_t b = a + 1;
    while (!is_fixed(b)) ++b;
    const std::size_t m = b - a - 1;
    if (m > 0 && g > 0) {
      diag.assign(m, (1 - g) + 2 * g);
      off.assign(m - 1, 0.0);
      rhs.assign(m, 0.0);
      for (std::size_t r = 0; r < m; ++r) {
        const std::size_t k = a + 1 + r;
        const double c = (p(k - 1) - p(k)).dot(n[k]) + (p(k + 1) - p(k)).dot(n[k]);
        rhs[r] = (1 - g) * t_star[k] + g * c;
        if (r + 1 < m) off[r] = -g * n[k].dot(n[k + 1]);
      }
      rhs.front() += g * n[a].dot(n[a + 1]) * out.t[a];
      rhs.back() += g * n[b - 1].dot(n[b]) * out.t[b];
      const std::vector<double> t = solve_spd_tridiagonal(diag, off, rhs);
      // Positive definite by construction; keep the projections if rounding ever says otherwise.
      if (std::isfinite(t.front()))
        for (std::size_t r = 0; r < m; ++r) out.t[a + 1 + r] = t[r];
    }
    a = b;
  }
  out.points.resize(K);
  for (std::size_t k = 0; k < K; ++k) out.points[k] = p(k) + out.t[k] * n[k];
  return out;
}

}  // namespace cloudcurves

namespace cloudcurves {

SmoothProjection smooth_projection_closed(const std::vector<Ray>& rays, const std::vector<double>& t_star,
                                          double gamma, const std::vector<bool>& fixed) {
  const std::vector<Vec3d> n = checked_directions("smooth_projection_closed", rays, t_star, gamma, fixed, 3);
  const std::size_t K = rays.size();
  std::size_t cut = K;  // the first fixed node, if any
  for (std::size_t k = 0; k < fixed.size() && cut == K; ++k)
    if (fixed[k]) cut = k;
  if (cut == K && gamma == 1) cut = 0;  // see the header
  SmoothProjection out;
  if (cut < K) {
    // The open chain from the cut round to itself (its copy last); the ends are fixed there.
    std::vector<Ray> chain(K + 1);
    std::vector<double> t(K + 1);
    std::vector<bool> chain_fixed(K + 1, false);
    for (std::size_t j = 0; j <= K; ++j) {
      const std::size_t k = (cut + j) % K;
      chain[j] = rays[k];
      t[j] = t_star[k];
      chain_fixed[j] = !fixed.empty() && fixed[k];
    }
    const SmoothProjection s = smooth_projection(chain, t, gamma, chain_fixed);
    out.t.resize(K);
    for (std::size_t j = 0; j < K; ++j) out.t[(cut + j) % K] = s.t[j];
  } else {
    // Rows k = 0..K-1 (indices mod K): ((1-g) + 2g) t_k - g (n_k-1 . n_k) t_k-1 - g (n_k . n_k+1) t_k+1
    // = (1-g) t*_k + g c_k. The corners A(0, K-1) and A(K-1, 0) are removed by Sherman-Morrison:
    // A = T + u v^T with u = (-b_0, 0, .., 0, corner), v = (1, 0, .., 0, -corner / b_0).
    const double g = gamma;
    const auto& p = [&](std::size_t k) -> const Vec3d& { return rays[k % K].origin; };
    std::vector<double> sub(K), diag(K, (1 - g) + 2 * g), super(K), rhs(K);
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t prev = (k + K - 1) % K, next = (k + 1) % K;
      sub[k] = -g * n[prev].dot(n[k]);
      super[k] = -g * n[k].dot(n[next]);
      const double c = (p(prev) - p(k)).dot(n[k]) + (p(next) - p(k)).dot(n[k]);
      rhs[k] = (1 - g) * t_star[k] + g * c;
    }
    const double corner = sub[0];  // A(0, K-1) = A(K-1, 0) (symmetric)
    const double b0 = diag[0];
    diag[0] -= -b0;                              // b_0 - gamma_SM with gamma_SM = -b_0
    diag[K - 1] -= corner * corner / -b0;        // b_K-1 - corner^2 / gamma_SM
    std::vector<double> u(K, 0.0);
    u[0] = -b0;
    u[K - 1] = corner;
    const std::vector<double> x = solve_tridiagonal(sub, diag, super, rhs);
    const std::vector<double> z = solve_tridiagonal(sub, diag, super, u);
    const double vx = x[0] + corner / -b0 * x[K - 1], vz = z[0] + corner / -b0 * z[K - 1];
    const double factor = vx / (1 + vz);
    out.t.resize(K);
    for (std::size_t k = 0; k < K; ++k) out.t[k] = x[k] - factor * z[k];
    // Positive definite for gamma < 1; keep the projections if rounding ever says otherwise.
    for (double t : out.t)
      if (!std::isfinite(t)) {
        out.t = t_star;
        break;
      }
  }
  out.points.resize(K);
  for (std::size_t k = 0; k < K; ++k) out.points[k] = rays[k].origin + out.t[k] * n[k];
  return out;
}

}  // namespace cloudcurves
