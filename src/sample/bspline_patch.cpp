#include <cloudcurves/sample/bspline_patch.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/surface_sampler.h>
#include <cloudcurves/spline/bspline.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace cloudcurves::sample {
namespace {

constexpr int kDegree = 3;

// Clamped uniform knot vector for n control points: n + 4 knots.
std::vector<double> clamped_uniform_knots(int n) {
  const int spans = n - kDegree;
  std::vector<double> knots(static_cast<std::size_t>(n + kDegree + 1));
  for (int k = 0; k < n + kDegree + 1; ++k) {
    const int i = std::clamp(k - kDegree, 0, spans);
    knots[static_cast<std::size_t>(k)] = static_cast<double>(i) / spans;
  }
  return knots;
}

// Non-zero basis functions and their first `order` derivatives at u (spline/bspline.h). Outside
// [0, 1] the end span is used, which continues its polynomial piece.
struct Basis {
  int span = 0;
  double d[3][kDegree + 1] = {};
};

Basis basis(const std::vector<double>& U, int n, double u, int order) {
  Basis b;
  const int spans = n - kDegree;
  const int k = static_cast<int>(std::floor(u * spans));
  b.span = kDegree + std::clamp(k, 0, spans - 1);
  basis_derivatives(U, kDegree, static_cast<std::size_t>(b.span), u, order, &b.d[0][0]);
  return b;
}

bool finite(const Vec3d& v) { return v.allFinite(); }

}  // namespace

BSplinePatch::BSplinePatch(std::vector<Vec3d> control, int nu, int nv) : nu_(nu), nv_(nv), control_(std::move(control)) {
  if (nu < kDegree + 1 || nv < kDegree + 1)
    throw Error("BSplinePatch: nu=" + std::to_string(nu) + ", nv=" + std::to_string(nv) +
                " but a bicubic patch needs at least 4 x 4 control points");
  if (control_.size() != static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv))
    throw Error("BSplinePatch: " + std::to_string(control_.size()) + " control points for nu=" + std::to_string(nu) +
                " x nv=" + std::to_string(nv));
  for (std::size_t i = 0; i < control_.size(); ++i)
    if (!finite(control_[i])) throw Error("BSplinePatch: control point " + std::to_string(i) + " is not finite");
  knots_u_ = clamped_uniform_knots(nu);
  knots_v_ = clamped_uniform_knots(nv);

  // Coarse grid: cells for ray and closest-point starts, the area-element bound, the box start.
  grid_ = 32;
  const int g = grid_ * 4 + 1;
  grid_points_.resize(static_cast<std::size_t>(g) * g);
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const double u = static_cast<double>(i) / (g - 1), v = static_cast<double>(j) / (g - 1);
      grid_points_[static_cast<std::size_t>(j) * g + i] = point(u, v);
      max_element_ = std::max(max_element_, area_element(u, v));
    }
  max_element_ *= 1.1;  // the grid is fine enough that the true maximum is within 1% of it
  cells_.reserve(static_cast<std::size_t>(grid_) * grid_);
  for (int cj = 0; cj < grid_; ++cj)
    for (int ci = 0; ci < grid_; ++ci) {
      Cell c;
      c.u = (ci + 0.5) / grid_;
      c.v = (cj + 0.5) / grid_;
      c.centre = grid_points_[static_cast<std::size_t>(4 * cj + 2) * g + (4 * ci + 2)];
      double r = 0;
      for (int b = 0; b <= 4; ++b)
        for (int a = 0; a <= 4; ++a)
          r = std::max(r, (grid_points_[static_cast<std::size_t>(4 * cj + b) * g + (4 * ci + a)] - c.centre).norm());
      c.radius = 1.25 * r + 1e-9;
      cells_.push_back(c);
    }

  // Surface bounding box: grid extremes refined by a pattern search on each coordinate.
  for (int axis = 0; axis < 3; ++axis)
    for (int sense = -1; sense <= 1; sense += 2) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < grid_points_.size(); ++k)
        if (sense * grid_points_[k][axis] > sense * grid_points_[best][axis]) best = k;
      double u = static_cast<double>(best % g) / (g - 1), v = static_cast<double>(best / g) / (g - 1);
      double value = sense * point(u, v)[axis];
      double h = 1.0 / (g - 1);
      for (int iter = 0; iter < 2000 && h > 1e-13; ++iter) {
        double bu = u, bv = v, bval = value;
        for (int b = -2; b <= 2; ++b)
          for (int a = -2; a <= 2; ++a) {
            const double tu = std::clamp(u + 0.5 * h * a, 0.0, 1.0), tv = std::clamp(v + 0.5 * h * b, 0.0, 1.0);
            const double val = sense * point(tu, tv)[axis];
            if (val > bval) bval = val, bu = tu, bv = tv;
          }
        if (bu == u && bv == v) h *= 0.5;
        u = bu, v = bv, value = bval;
      }
      if (sense < 0) box_.min[axis] = -value;
      else box_.max[axis] = value;
    }
}

Vec3d BSplinePatch::point(double u, double v) const {
  const Basis bu = basis(knots_u_, nu_, u, 0), bv = basis(knots_v_, nv_, v, 0);
  Vec3d s = Vec3d::Zero();
  for (int b = 0; b <= kDegree; ++b) {
    Vec3d row = Vec3d::Zero();
    const int j = bv.span - kDegree + b;
    for (int a = 0; a <= kDegree; ++a)
      row += bu.d[0][a] * control_[static_cast<std::size_t>(j) * nu_ + (bu.span - kDegree + a)];
    s += bv.d[0][b] * row;
  }
  return s;
}

PatchDerivatives BSplinePatch::derivatives(double u, double v) const {
  const Basis bu = basis(knots_u_, nu_, u, 2), bv = basis(knots_v_, nv_, v, 2);
  PatchDerivatives d{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero()};
  for (int b = 0; b <= kDegree; ++b) {
    const int j = bv.span - kDegree + b;
    Vec3d r0 = Vec3d::Zero(), r1 = Vec3d::Zero(), r2 = Vec3d::Zero();
    for (int a = 0; a <= kDegree; ++a) {
      const Vec3d& p = control_[static_cast<std::size_t>(j) * nu_ + (bu.span - kDegree + a)];
      r0 += bu.d[0][a] * p;
      r1 += bu.d[1][a] * p;
      r2 += bu.d[2][a] * p;
    }
    d.s += bv.d[0][b] * r0;
    d.su += bv.d[0][b] * r1;
    d.suu += bv.d[0][b] * r2;
    d.sv += bv.d[1][b] * r0;
    d.suv += bv.d[1][b] * r1;
    d.svv += bv.d[2][b] * r0;
  }
  return d;
}

PatchDerivatives BSplinePatch::first_derivatives(double u, double v) const {
  const Basis bu = basis(knots_u_, nu_, u, 1), bv = basis(knots_v_, nv_, v, 1);
  PatchDerivatives d{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero()};
  for (int b = 0; b <= kDegree; ++b) {
    const int j = bv.span - kDegree + b;
    Vec3d r0 = Vec3d::Zero(), r1 = Vec3d::Zero();
    for (int a = 0; a <= kDegree; ++a) {
      const Vec3d& p = control_[static_cast<std::size_t>(j) * nu_ + (bu.span - kDegree + a)];
      r0 += bu.d[0][a] * p;
      r1 += bu.d[1][a] * p;
    }
    d.s += bv.d[0][b] * r0;
    d.su += bv.d[0][b] * r1;
    d.sv += bv.d[1][b] * r0;
  }
  return d;
}

Vec3d BSplinePatch::normal(double u, double v) const {
  const PatchDerivatives d = first_derivatives(u, v);
  return d.su.cross(d.sv).normalized();
}

double BSplinePatch::area_element(double u, double v) const {
  const PatchDerivatives d = first_derivatives(u, v);
  return d.su.cross(d.sv).norm();
}

PatchCurvature BSplinePatch::curvature(double u, double v) const {
  const PatchDerivatives d = derivatives(u, v);
  const Vec3d n = d.su.cross(d.sv).normalized();
  Eigen::Matrix2d first, second;
  first << d.su.dot(d.su), d.su.dot(d.sv), d.su.dot(d.sv), d.sv.dot(d.sv);
  // Convex positive: minus the second fundamental form (a sphere's S_uu . n_out is negative).
  second << -d.suu.dot(n), -d.suv.dot(n), -d.suv.dot(n), -d.svv.dot(n);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver(second, first);
  PatchCurvature c;
  c.k1 = solver.eigenvalues()(1);
  c.k2 = solver.eigenvalues()(0);
  const Eigen::Vector2d e1 = solver.eigenvectors().col(1), e2 = solver.eigenvectors().col(0);
  c.d1 = (e1.x() * d.su + e1.y() * d.sv).normalized();
  c.d2 = (e2.x() * d.su + e2.y() * d.sv).normalized();
  return c;
}

double BSplinePatch::area() const {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const int su = nu_ - kDegree, sv = nv_ - kDegree;
  double total = 0;
  for (int j = 0; j < sv; ++j)
    for (int i = 0; i < su; ++i)
      for (int b = 0; b < 8; ++b)
        for (int a = 0; a < 8; ++a) {
          const double u = (i + 0.5 + 0.5 * x[a]) / su, v = (j + 0.5 + 0.5 * x[b]) / sv;
          total += w[a] * w[b] * area_element(u, v);
        }
  return total * 0.25 / (su * sv);
}

std::vector<PatchHit> BSplinePatch::line_hits(const Vec3d& p, const Vec3d& n_in) const {
  std::vector<PatchHit> hits;
  const double len = n_in.norm();
  if (!(len > 0) || !p.allFinite() || !n_in.allFinite()) return hits;
  const Vec3d n = n_in / len;
  const double scale = 1.0 + box_.diagonal();
  for (const Cell& cell : cells_) {
    const Vec3d w = cell.centre - p;
    const double along = w.dot(n);
    if ((w - along * n).squaredNorm() > cell.radius * cell.radius) continue;
    double u = cell.u, v = cell.v, t = along;
    bool converged = false;
    for (int iter = 0; iter < 60; ++iter) {
      const PatchDerivatives d = derivatives(u, v);
      const Vec3d f = d.s - p - t * n;
      Eigen::Matrix3d J;
      J.col(0) = d.su;
      J.col(1) = d.sv;
      J.col(2) = -n;
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(J);
      if (!lu.isInvertible()) break;
      Eigen::Vector3d step = lu.solve(-f);
      const double duv = std::max(std::abs(step(0)), std::abs(step(1)));
      if (duv > 0.25) step *= 0.25 / duv;  // keep far starts from jumping across the patch
      u += step(0), v += step(1), t += step(2);
      if (u < -0.5 || u > 1.5 || v < -0.5 || v > 1.5) break;
      if (std::abs(step(0)) + std::abs(step(1)) < 1e-15 && std::abs(step(2)) < 1e-15 * scale) {
        converged = true;
        break;
      }
      if (f.norm() < 1e-13 * scale && iter > 2) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      // Converged to rounding but the steps never reached exactly zero: accept on the residual.
      const Vec3d f = point(u, v) - p - t * n;
      converged = f.norm() < 1e-10 && u > -0.5 && u < 1.5 && v > -0.5 && v < 1.5;
    }
    if (!converged) continue;
    const double tol = 1e-12;
    if (u < -tol || u > 1 + tol || v < -tol || v > 1 + tol) continue;
    u = std::clamp(u, 0.0, 1.0), v = std::clamp(v, 0.0, 1.0);
    const Vec3d s = point(u, v);
    if ((s - p - t * n).norm() > 1e-10) continue;
    bool duplicate = false;
    for (const PatchHit& h : hits)
      if (std::abs(h.u - u) < 1e-9 && std::abs(h.v - v) < 1e-9) duplicate = true;
    if (!duplicate) hits.push_back({t / len, u, v, s});
  }
  return hits;
}

std::optional<PatchHit> BSplinePatch::intersect_line(const Vec3d& p, const Vec3d& n) const {
  const std::vector<PatchHit> hits = line_hits(p, n);
  std::optional<PatchHit> best;
  for (const PatchHit& h : hits)
    if (!best || std::abs(h.t) < std::abs(best->t)) best = h;
  return best;
}

std::optional<PatchHit> BSplinePatch::intersect_ray(const Vec3d& p, const Vec3d& n) const {
  const std::vector<PatchHit> hits = line_hits(p, n);
  std::optional<PatchHit> best;
  for (const PatchHit& h : hits)
    if (h.t >= 0 && (!best || h.t < best->t)) best = h;
  return best;
}

PatchClosest BSplinePatch::closest_point(const Vec3d& p) const {
  const int g = grid_ * 4 + 1;
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < grid_points_.size(); ++k) {
    const double d2 = (grid_points_[k] - p).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = k;
  }
  double u = static_cast<double>(best % g) / (g - 1), v = static_cast<double>(best / g) / (g - 1);
  double f = best_d2;
  for (int iter = 0; iter < 100; ++iter) {
    const PatchDerivatives d = derivatives(u, v);
    const Vec3d r = d.s - p;
    const Eigen::Vector2d grad(r.dot(d.su), r.dot(d.sv));
    Eigen::Matrix2d H;
    H << d.su.dot(d.su) + r.dot(d.suu), d.su.dot(d.sv) + r.dot(d.suv), d.su.dot(d.sv) + r.dot(d.suv),
        d.sv.dot(d.sv) + r.dot(d.svv);
    if (!(H(0, 0) > 0 && H.determinant() > 0)) {  // not convex here: Gauss-Newton
      H << d.su.dot(d.su), d.su.dot(d.sv), d.su.dot(d.sv), d.sv.dot(d.sv);
    }
    Eigen::Vector2d step = -H.ldlt().solve(grad);
    // Bounds: a coordinate at its bound whose step points outward is frozen, the other re-solved.
    const bool fix_u = (u <= 0 && step(0) < 0) || (u >= 1 && step(0) > 0);
    const bool fix_v = (v <= 0 && step(1) < 0) || (v >= 1 && step(1) > 0);
    if (fix_u && fix_v) break;
    if (fix_u) step = Eigen::Vector2d(0, -grad(1) / H(1, 1));
    if (fix_v) step = Eigen::Vector2d(-grad(0) / H(0, 0), 0);
    double lambda = 1;
    double nu = u, nv = v, nf = f;
    for (int ls = 0; ls < 40; ++ls) {
      nu = std::clamp(u + lambda * step(0), 0.0, 1.0);
      nv = std::clamp(v + lambda * step(1), 0.0, 1.0);
      nf = (point(nu, nv) - p).squaredNorm();
      if (nf <= f) break;
      lambda *= 0.5;
    }
    if (nf > f) break;
    const double moved = std::abs(nu - u) + std::abs(nv - v);
    u = nu, v = nv, f = nf;
    if (moved < 1e-16) break;
  }
  PatchClosest c;
  c.u = u, c.v = v;
  c.point = point(u, v);
  c.distance = (c.point - p).norm();
  return c;
}

const BSplinePatch& paper_test_surface() {
  static const BSplinePatch patch = [] {
    const int nu = 7, nv = 5;
    std::vector<Vec3d> net(static_cast<std::size_t>(nu) * nv);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double s = 2.0 * i / (nu - 1) - 1.0;  // -1 .. 1 along the length
        const double t = static_cast<double>(j) / (nv - 1);  // 0 (sole line) .. 1 (top line)
        const double x = 123.0 * s * (1.0 - 0.15 * t) + 6.0 * t;
        const double z = 102.0 * t + 14.0 * s * s * (1.0 - t) - 5.0 * s * (1.0 - t);
        const double y = -(22.0 * (1.0 - s * s) + 12.0 * t * (2.0 - t)) + 7.0 * s * t;
        net[static_cast<std::size_t>(j) * nu + i] = Vec3d(x, y, z);
      }
    // Scale and shift the net per axis so that the surface box is [0,246] x [0,38] x [0,102]: an
    // affine map of the control points maps the surface the same way (partition of unity).
    const BSplinePatch raw(net, nu, nv);
    const Vec3d target(246.0, 38.0, 102.0);
    const Vec3d scale = target.cwiseQuotient(raw.bounding_box().extent());
    for (Vec3d& q : net) q = (q - raw.bounding_box().min).cwiseProduct(scale);
    return BSplinePatch(net, nu, nv);
  }();
  return patch;
}

namespace {

// Area-uniform draw: (u, v) uniform, accepted with probability |Su x Sv| / bound.
SurfaceSample draw_patch(const BSplinePatch& patch, double bound, Rng& rng) {
  for (;;) {
    const double u = rng.uniform(), v = rng.uniform();
    const PatchDerivatives d = patch.first_derivatives(u, v);
    const Vec3d cross = d.su.cross(d.sv);
    const double element = cross.norm();
    if (rng.uniform() * bound >= element) continue;
    SurfaceSample s;
    s.point = d.s;
    s.normal = cross / element;
    s.param = {u, v};
    return s;
  }
}

}  // namespace

PatchSamples sample_bspline_patch_with_params(const BSplinePatch& patch, const SampleOptions& options) {
  const char* fn = "sample_bspline_patch";
  validate(options, fn);
  PatchSamples out;
  const std::size_t n = options.points;
  out.cloud.points.resize(n);
  if (options.normals) out.cloud.normals.resize(n);
  out.uv.resize(n);
  out.exact.resize(n);
  const double bound = patch.max_area_element();
  draw_samples(
      options, fn,
      [&patch, bound](Rng& rng) { return draw_patch(patch, bound, rng); },
      [&](std::size_t i, const SurfaceSample& s, double offset) {
        out.cloud.points[i] = (s.point + offset * s.normal).cast<float>();
        if (options.normals) out.cloud.normals[i] = s.normal.cast<float>();
        out.uv[i] = s.param;
        out.exact[i] = s.point;
      });
  return out;
}

Cloud sample_bspline_patch(const BSplinePatch& patch, const SampleOptions& options) {
  const double bound = patch.max_area_element();
  return sample_surface(options, "sample_bspline_patch",
                        [&patch, bound](Rng& rng) { return draw_patch(patch, bound, rng); });
}

Cloud sample_bspline_patch(const SampleOptions& options) { return sample_bspline_patch(paper_test_surface(), options); }

}  // namespace cloudcurves::sample
