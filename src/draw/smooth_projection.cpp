// Smooth projection, method.md A.6 (see draw/smooth_projection.h).
#include <cloudcurves/draw/smooth_projection.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/spline/linear.h>

#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves {

SmoothProjection smooth_projection(const std::vector<Ray>& rays, const std::vector<double>& t_star, double gamma,
                                   const std::vector<bool>& fixed) {
  const char* fn = "smooth_projection";
  if (!(gamma >= 0 && gamma <= 1)) {
    std::ostringstream msg;
    msg << fn << ": gamma=" << gamma << " must be in [0, 1]";
    throw Error(msg.str());
  }
  const std::size_t K = rays.size();
  if (K < 2) throw Error(std::string(fn) + ": " + std::to_string(K) + " nodes, needs at least 2");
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
