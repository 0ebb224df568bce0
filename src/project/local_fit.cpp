// The robust projection's local fit: weighted PCA frame, quadric height field, ray intersection,
// iterated to a fixed point.
#include "local_fit.h"

#include <cloudcurves/core/error.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace cloudcurves {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Near {
  double dist2;
  std::uint32_t index;
  Vec3d point;
};

// Sorted by (distance, index) so that the brute-force and k-d tree searches hand the fit the same
// sequence (the sums then agree to the last bit when the sets agree).
void sort_near(std::vector<Near>& near) {
  std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) {
    return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
  });
}

struct FitStep {
  bool ok = false;         // false: degenerate neighbourhood
  bool intersects = false;
  double s = 0;            // move along the ray to the intersection
  double radius = 0;       // neighbourhood radius R
  double residual_rms = 0;
  bool quadric = false;
};

// One fit around x (neighbours sorted nearest first) and the ray x + s n intersected with it.
FitStep fit_step(const std::vector<Near>& near, const Vec3d& x, const Vec3d& n) {
  FitStep step;
  if (near.size() < 3) return step;
  const double r2 = near.back().dist2;
  step.radius = std::sqrt(r2);
  // Weights (1 - d^2/R^2)^2 vanish at the k-th distance R, which moves continuously with x, so the
  // fit (and the fixed-point map) is continuous while neighbours enter and leave.
  std::vector<double> w(near.size());
  double wsum = 0;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const double f = r2 > 0 ? 1.0 - near[i].dist2 / r2 : 1.0;
    w[i] = f * f;
    wsum += w[i];
  }
  if (!(wsum > 0)) {  // every neighbour at the same distance: equal weights
    std::fill(w.begin(), w.end(), 1.0);
    wsum = static_cast<double>(w.size());
  }
  Vec3d mu = Vec3d::Zero();
  for (std::size_t i = 0; i < near.size(); ++i) mu += w[i] * near[i].point;
  mu /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < near.size(); ++i) {
    const Vec3d d = near[i].point - mu;
    cov += w[i] * d * d.transpose();
  }
  cov /= wsum;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  if (!(lambda(1) > 1e-12 * lambda(2)) || !(lambda(2) > 0)) return step;  // a line or a point
  const Vec3d nu = eig.eigenvectors().col(0), e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  step.ok = true;

  // Quadric height field w = c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2 in the PCA frame, with
  // (u, v) scaled by the extent so the normal equations stay well conditioned.
  const double scale = std::sqrt(lambda(2)) > 0 ? 1.0 / std::sqrt(lambda(2)) : 1.0;
  Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
  std::size_t effective = 0;
  for (double wi : w) effective += wi > 0;
  if (effective >= 6) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = 0; i < near.size(); ++i) {
      const Vec3d d = near[i].point - mu;
      const double u = d.dot(e1) * scale, v = d.dot(e2) * scale;
      Eigen::Matrix<double, 6, 1> phi;
      phi << 1, u, v, u * u, u * v, v * v;
      A += w[i] * phi * phi.transpose();
      b += w[i] * phi * d.dot(nu);
    }
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
    const Eigen::VectorXd diag = ldlt.vectorD();
    const double dmax = diag.cwiseAbs().maxCoeff();
    // A neighbourhood too thin in one tangent direction cannot fix its curvature: keep the plane.
    if (ldlt.info() == Eigen::Success && diag.minCoeff() > 1e-9 * dmax) {
      c = ldlt.solve(b);
      step.quadric = c.allFinite();
      if (!step.quadric) c.setZero();
    }
  }
  auto height = [&](double u, double v) { return c(0) + c(1) * u + c(2) * v + c(3) * u * u + c(4) * u * v + c(5) * v * v; };
  double res2 = 0;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const Vec3d d = near[i].point - mu;
    const double r = d.dot(nu) - height(d.dot(e1) * scale, d.dot(e2) * scale);
    res2 += w[i] * r * r;
  }
  step.residual_rms = std::sqrt(res2 / wsum);

  // Ray in the frame: u(s) = u0 + s du, ... (u, v scaled), height h(s) = h0 + s dh; solve
  // h(s) - f(u(s), v(s)) = 0, a quadratic A2 s^2 + A1 s + A0.
  const Vec3d d0 = x - mu;
  const double u0 = d0.dot(e1) * scale, v0 = d0.dot(e2) * scale, h0 = d0.dot(nu);
  const double du = n.dot(e1) * scale, dv = n.dot(e2) * scale, dh = n.dot(nu);
  const double A2 = -(c(3) * du * du + c(4) * du * dv + c(5) * dv * dv);
  const double A1 = dh - (c(1) * du + c(2) * dv + 2 * c(3) * u0 * du + c(4) * (u0 * dv + v0 * du) + 2 * c(5) * v0 * dv);
  const double A0 = h0 - height(u0, v0);
  double s = kNaN;
  if (std::abs(A2) * step.radius <= 1e-12 * std::abs(A1)) {
    if (A1 != 0) s = -A0 / A1;
  } else {
    const double disc = A1 * A1 - 4 * A2 * A0;
    if (disc >= 0) {
      // Stable roots; the one nearer x is -2 A0 / (A1 + sign(A1) sqrt(disc)).
      const double q = -0.5 * (A1 + std::copysign(std::sqrt(disc), A1));
      const double r1 = q != 0 ? A0 / q : kNaN, r2 = q / A2;
      s = !(std::abs(r2) < std::abs(r1)) && std::isfinite(r1) ? r1 : r2;
    }
  }
  if (!std::isfinite(s) && std::abs(dh) > 1e-6) {
    // The ray passes beside the fitted quadric (a cap of the outer layer of a thick cloud, seen
    // from outside, curves away): step to the PCA plane instead; the next fit is better placed.
    s = -h0 / dh;
    step.quadric = false;
  }
  step.intersects = std::isfinite(s);
  step.s = s;
  return step;
}

template <class Neighbours>
LocalFitResult fit_loop(const Ray& ray, double t_start, const LocalFitOptions& options, const char* function,
                        Neighbours neighbours) {
  std::ostringstream msg;
  if (!ray.origin.allFinite()) msg << function << ": ray.origin is not finite";
  else if (!ray.direction.allFinite() || !(ray.direction.norm() > 0)) msg << function << ": ray.direction is zero or not finite";
  else if (!std::isfinite(t_start)) msg << function << ": t_start=" << t_start << " is not finite";
  else if (options.neighbours < 3) msg << function << ": options.neighbours=" << options.neighbours << " must be at least 3";
  else if (options.max_neighbours < options.neighbours) msg << function << ": options.max_neighbours=" << options.max_neighbours << " is below neighbours=" << options.neighbours;
  else if (!(options.noise_ratio >= 0) || !std::isfinite(options.noise_ratio)) msg << function << ": options.noise_ratio=" << options.noise_ratio << " must be non-negative and finite";
  else if (options.max_iterations < 1) msg << function << ": options.max_iterations=" << options.max_iterations << " must be at least 1";
  else if (!(options.eps > 0) || !std::isfinite(options.eps)) msg << function << ": options.eps=" << options.eps << " must be positive and finite";
  if (!msg.str().empty()) throw Error(msg.str());

  const Vec3d n = ray.direction.normalized();
  LocalFitResult result;
  double t = t_start;
  std::vector<Near> near;
  std::size_t k = static_cast<std::size_t>(options.neighbours);
  bool have_previous = false;
  double t_previous = 0, s_previous = 0;
  std::size_t k_previous = k;
  double radius_hint = 0;  // a radius holding at least k points around x, 0 when unknown
  const auto k_max = static_cast<std::size_t>(options.max_neighbours);
  for (int it = 1; it <= options.max_iterations; ++it) {
    const Vec3d x = ray.origin + t * n;
    neighbours(x, k, radius_hint, near);
    FitStep step = fit_step(near, x, n);
    // Thick cloud: widen the neighbourhood (only ever grows, so this ends).
    while (step.ok && options.noise_ratio > 0 && k < k_max && near.size() == k &&
           step.radius < options.noise_ratio * step.residual_rms) {
      // R grows as sqrt(k) on a surface: aim at the k that satisfies the rule, at least double.
      const double want = static_cast<double>(k) * std::pow(options.noise_ratio * step.residual_rms / step.radius, 2);
      const std::size_t k_old = k;
      k = std::min(k_max, std::max(2 * k, static_cast<std::size_t>(std::min(want, 1e9))));
      radius_hint = step.radius * std::sqrt(static_cast<double>(k) / static_cast<double>(k_old)) * 1.25;
      neighbours(x, k, radius_hint, near);
      step = fit_step(near, x, n);
    }
    result.iterations = it;
    result.neighbours = near.size();
    if (!step.ok) {
      result.status = LocalFitStatus::degenerate;
      result.point = Vec3d::Constant(kNaN);
      result.t = kNaN;
      return result;
    }
    result.residual_rms = step.residual_rms;
    result.quadric = step.quadric;
    if (!step.intersects) {
      result.status = LocalFitStatus::no_intersection;
      result.point = Vec3d::Constant(kNaN);
      result.t = kNaN;
      return result;
    }
    // The fixed point of t -> t + s(t) is a root of s(t); secant steps on s converge in a few
    // iterations where plain steps creep (s(t) is smooth, the fit's weights being continuous).
    double move = step.s;
    if (k != k_previous) have_previous = false;  // a wider fit is another function of t
    k_previous = k;
    if (have_previous && step.s != s_previous) {
      const double secant = -step.s * (t - t_previous) / (step.s - s_previous);
      if (std::isfinite(secant) && std::abs(secant) <= 4 * std::abs(step.s) + options.eps) move = secant;
    }
    // A step longer than the neighbourhood would trust the fit where it has no points.
    move = std::clamp(move, -step.radius, step.radius);
    have_previous = true;
    t_previous = t;
    s_previous = step.s;
    if (std::abs(step.s) < options.eps) {
      // Converged: the intersection with the last fit.
      t += step.s;
      result.t = t;
      result.point = ray.origin + t * n;
      result.status = LocalFitStatus::converged;
      return result;
    }
    t += move;
    result.t = t;
    result.point = ray.origin + t * n;
    // The k nearest of the new estimate lie within R + |move| of it.
    radius_hint = step.radius + std::abs(move);
  }
  result.status = LocalFitStatus::iteration_cap;
  return result;
}

}  // namespace

LocalFitResult intersect_local_fit(const KdTree& tree, const Ray& ray, double t_start, const LocalFitOptions& options) {
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  std::vector<Neighbour> found;
  const Cloud& cloud = tree.cloud();
  auto take = [&](const Vec3d& x, std::uint32_t i, std::vector<Near>& near) {
    const Vec3d p = cloud.points[i].cast<double>();
    near.push_back({(p - x).squaredNorm(), i, p});
  };
  return fit_loop(ray, t_start, options, "intersect_local_fit",
                  [&](const Vec3d& x, std::size_t k, double hint, std::vector<Near>& near) {
    near.clear();
    // nanoflann's k-nearest result set inserts in O(k), so large k goes through a radius query
    // (a radius known to hold k points), then the k nearest of those.
    if (k > 64 && hint > 0 && k <= tree.size()) {
      for (double r = hint * (1 + 1e-5) + 1e-12;; r *= 1.5) {
        tree.radius(x.cast<float>(), static_cast<float>(r), found);
        if (found.size() < k && found.size() < tree.size()) continue;
        near.clear();
        for (const Neighbour& f : found) take(x, f.index, near);
        std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k - 1), near.end(),
                         [](const Near& a, const Near& b) { return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index); });
        near.resize(k);
        // The float query may drop points right at r; accept only a k-th distance safely inside.
        const double kth = std::sqrt(std::max_element(near.begin(), near.end(), [](const Near& a, const Near& b) {
                                       return a.dist2 < b.dist2;
                                     })->dist2);
        if (kth <= r * (1 - 1e-5)) break;
      }
      sort_near(near);
      return;
    }
    idx.resize(k);
    d2.resize(k);
    const std::size_t n_found = tree.knn(x.cast<float>(), k, idx.data(), d2.data());
    for (std::size_t i = 0; i < n_found; ++i) take(x, idx[i], near);
    sort_near(near);
  });
}

LocalFitResult intersect_local_fit_reference(const Cloud& cloud, const Ray& ray, double t_start,
                                             const LocalFitOptions& options) {
  std::vector<Near> all;
  return fit_loop(ray, t_start, options, "intersect_local_fit_reference",
                  [&](const Vec3d& x, std::size_t k, double, std::vector<Near>& near) {
    all.clear();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3d p = cloud.points[i].cast<double>();
      all.push_back({(p - x).squaredNorm(), static_cast<std::uint32_t>(i), p});
    }
    k = std::min(k, all.size());
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(), [](const Near& a, const Near& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
    });
    near.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k));
  });
}

}  // namespace cloudcurves
