#include <cloudcurves/estimate/normals.h>

#include <cloudcurves/core/error.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "core/frame.h"
#include "core/huge_pages.h"
#include "kernels.h"
#include "parallel_chunks.h"

namespace cloudcurves {

PlaneFit pca_normal(const Eigen::Matrix3d& covariance) {
  PlaneFit fit;
  fit.normal.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (!covariance.allFinite()) {
    fit.eigenvalues.setConstant(std::numeric_limits<double>::quiet_NaN());
    return fit;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance, Eigen::ComputeEigenvectors);
  // The closed form solves the characteristic cubic: near a double root its eigenvalues are only
  // good to ~sqrt(eps) x the largest (1e-8: a collinear set then looks 1e-8 wide), and so is the
  // smallest eigenvector when the two smallest eigenvalues are that close. Such sets (lines,
  // strips, isotropic blobs) are rare on surfaces: take the iterative QL solver there.
  {
    const Vec3d e = solver.eigenvalues();
    if (!(e(1) - e(0) > 1e-3 * std::abs(e(2)))) solver.compute(covariance, Eigen::ComputeEigenvectors);
  }
  fit.eigenvalues = solver.eigenvalues();
  const double largest = fit.eigenvalues(2);
  if (!(largest > 0) || !(fit.eigenvalues(1) > 1e-10 * largest)) return fit;
  fit.normal = solver.eigenvectors().col(0).normalized();
  fit.degenerate = !fit.normal.allFinite();
  if (fit.degenerate) fit.normal.setConstant(std::numeric_limits<double>::quiet_NaN());
  return fit;
}

namespace {

// Normal of the quadric w = c0 + a u + b v + A/2 u^2 + B u v + C/2 v^2 fitted to p and its k
// neighbours in the frame of `frame` (unit), on frame's side; `frame` itself when the system is
// singular.
Vec3f quadric_normal(const Vec3f* points, std::size_t i, const std::uint32_t* row, std::size_t k, const Vec3f& frame) {
  const Vec3d w = frame.cast<double>();
  const auto [u, v] = core_detail::tangent_frame(w);
  const Vec3f p = points[i];
  // Scale for conditioning: the farthest neighbour's distance (rows are nearest first; any
  // positive scale gives the same slopes in exact arithmetic).
  const double scale = (points[row[k - 1]] - p).cast<double>().norm();
  if (!(scale > 0)) return frame;
  const double inv_scale = 1.0 / scale;
  // Normal equations for x = (1, U, V, U^2/2, U V, V^2/2) from monomial sums (register
  // accumulators; an indexed 6 x 6 update was 3x slower). p itself is the row x = (1, 0, ...),
  // W = 0, hence s00 starts at 1.
  double s00 = 1, s10 = 0, s01 = 0, s20 = 0, s11 = 0, s02 = 0, s30 = 0, s21 = 0, s12 = 0, s03 = 0, s40 = 0, s31 = 0,
         s22 = 0, s13 = 0, s04 = 0;
  double r0 = 0, r10 = 0, r01 = 0, r20 = 0, r11 = 0, r02 = 0;
  const Vec3f uf = u.cast<float>(), vf = v.cast<float>(), wf = w.cast<float>();
  for (std::size_t j = 0; j < k; ++j) {
    const Vec3f d = points[row[j]] - p;
    const double U = d.dot(uf) * inv_scale, V = d.dot(vf) * inv_scale, W = d.dot(wf) * inv_scale;
    const double uu = U * U, uv = U * V, vv = V * V;
    s00 += 1;
    s10 += U;
    s01 += V;
    s20 += uu;
    s11 += uv;
    s02 += vv;
    s30 += uu * U;
    s21 += uu * V;
    s12 += U * vv;
    s03 += vv * V;
    s40 += uu * uu;
    s31 += uu * uv;
    s22 += uu * vv;
    s13 += uv * vv;
    s04 += vv * vv;
    r0 += W;
    r10 += W * U;
    r01 += W * V;
    r20 += W * uu;
    r11 += W * uv;
    r02 += W * vv;
  }
  // Lower triangle of the Gram matrix and the right-hand side.
  double m[6][6];
  m[0][0] = s00;
  m[1][0] = s10, m[1][1] = s20;
  m[2][0] = s01, m[2][1] = s11, m[2][2] = s02;
  m[3][0] = 0.5 * s20, m[3][1] = 0.5 * s30, m[3][2] = 0.5 * s21, m[3][3] = 0.25 * s40;
  m[4][0] = s11, m[4][1] = s21, m[4][2] = s12, m[4][3] = 0.5 * s31, m[4][4] = s22;
  m[5][0] = 0.5 * s02, m[5][1] = 0.5 * s12, m[5][2] = 0.5 * s03, m[5][3] = 0.25 * s22, m[5][4] = 0.5 * s13,
  m[5][5] = 0.25 * s04;
  const double r[6] = {r0, r10, r01, 0.5 * r20, r11, 0.5 * r02};
  for (int c = 0; c < 6; ++c) {
    const double diag = m[c][c];
    double s = diag;
    for (int t = 0; t < c; ++t) s -= m[c][t] * m[c][t];
    if (!(diag > 0) || !(s > 1e-10 * diag)) return frame;
    const double lcc = std::sqrt(s);
    m[c][c] = lcc;
    for (int q = c + 1; q < 6; ++q) {
      double t = m[q][c];
      for (int z = 0; z < c; ++z) t -= m[q][z] * m[c][z];
      m[q][c] = t / lcc;
    }
  }
  double x[6];
  for (int q = 0; q < 6; ++q) {
    double t = r[q];
    for (int z = 0; z < q; ++z) t -= m[q][z] * x[z];
    x[q] = t / m[q][q];
  }
  for (int q = 5; q >= 0; --q) {
    double t = x[q];
    for (int z = q + 1; z < 6; ++z) t -= m[z][q] * x[z];
    x[q] = t / m[q][q];
  }
  // The slopes are scale-free: dW/dU = dw/du.
  const Vec3d normal = w - x[1] * u - x[2] * v;
  const double len = normal.norm();
  if (!(len > 0) || !std::isfinite(len)) return frame;
  return (normal / len).cast<float>();
}

}  // namespace

std::vector<Vec3f> refine_normals(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours,
                                  const std::vector<Vec3f>& frames, const ProgressFn& progress) {
  const std::size_t n = points.size();
  if (neighbours.size() != n || frames.size() != n)
    throw Error("refine_normals: " + std::to_string(n) + " points, " + std::to_string(neighbours.size()) +
                " neighbour rows and " + std::to_string(frames.size()) + " frame normals");
  std::vector<Vec3f> normals;
  core_detail::assign_large(normals, n, Vec3f(Vec3f::Zero()));
  const Vec3f* P = points.data();
  estimate_detail::for_chunks(n, progress, "normals", [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      normals[i] = frames[i].allFinite() ? quadric_normal(P, i, neighbours.row(i), neighbours.count(i), frames[i])
                                         : frames[i];
  });
  return normals;
}

std::vector<Vec3f> estimate_normals(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours,
                                    NormalMethod method, const ProgressFn& progress) {
  const std::size_t n = points.size();
  if (neighbours.size() != n)
    throw Error("estimate_normals: the neighbour table has " + std::to_string(neighbours.size()) + " rows for " +
                std::to_string(n) + " points");
  std::vector<Vec3f> normals;
  core_detail::assign_large(normals, n, Vec3f(Vec3f::Zero()));
  estimate_detail::for_chunks(n, progress, "normals", [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint32_t* row = neighbours.row(i);
      const std::size_t k = neighbours.count(i);
      normals[i] = estimate_detail::pca_normal_at(points.data(), i, row, k);
      if (method == NormalMethod::quadric && normals[i].allFinite())
        normals[i] = quadric_normal(points.data(), i, row, k, normals[i]);
    }
  });
  return normals;
}

LocalPlane fit_local_plane(const Vec3f* points, const std::uint32_t* indices, std::size_t count) {
  LocalPlane plane;
  if (count < 3) return plane;
  for (std::size_t i = 0; i < count; ++i) plane.centroid += points[indices[i]].cast<double>();
  plane.centroid /= static_cast<double>(count);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3d v = points[indices[i]].cast<double>() - plane.centroid;
    covariance += v * v.transpose();
  }
  plane.fit = pca_normal(covariance);
  return plane;
}

}  // namespace cloudcurves
