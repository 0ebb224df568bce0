// The robust projection's local fit: weighted PCA frame, quadric height field, ray intersection,
// iterated to a fixed point.
#include <cloudcurves/project/local_fit.h>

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
  else if (options.max_iterations < 1) msg << function << ": options.max_iterations=" << options.max_iterations << " must be at least 1";
  else if (!(options.eps > 0) || !std::isfinite(options.eps)) msg << function << ": options.eps=" << options.eps << " must be positive and finite";
  if (!msg.str().empty()) throw Error(msg.str());

  const Vec3d n = ray.direction.normalized();
  LocalFitResult result;
  double t = t_start;
  std::vector<Near> near;
  for (int it = 1; it <= options.max_iterations; ++it) {
    const Vec3d x = ray.origin + t * n;
    neighbours(x, static_cast<std::size_t>(options.neighbours), near);
    const FitStep step = fit_step(near, x, n);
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
    // A step longer than the neighbourhood would trust the fit where it has no points.
    const double s = std::clamp(step.s, -step.radius, step.radius);
    t += s;
    result.t = t;
    result.point = ray.origin + t * n;
    if (std::abs(s) < options.eps) {
      result.status = LocalFitStatus::converged;
      return result;
    }
  }
  result.status = LocalFitStatus::iteration_cap;
  return result;
}

}  // namespace

LocalFitResult intersect_local_fit(const KdTree& tree, const Ray& ray, double t_start, const LocalFitOptions& options) {
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  const Cloud& cloud = tree.cloud();
  return fit_loop(ray, t_start, options, "intersect_local_fit", [&](const Vec3d& x, std::size_t k, std::vector<Near>& near) {
    idx.resize(k);
    d2.resize(k);
    const std::size_t found = tree.knn(x.cast<float>(), k, idx.data(), d2.data());
    near.clear();
    for (std::size_t i = 0; i < found; ++i) {
      const Vec3d p = cloud.points[idx[i]].cast<double>();
      near.push_back({(p - x).squaredNorm(), idx[i], p});
    }
    sort_near(near);
  });
}

LocalFitResult intersect_local_fit_reference(const Cloud& cloud, const Ray& ray, double t_start,
                                             const LocalFitOptions& options) {
  std::vector<Near> all;
  return fit_loop(ray, t_start, options, "intersect_local_fit_reference", [&](const Vec3d& x, std::size_t k, std::vector<Near>& near) {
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
