#include <cloudcurves/estimate/cubic_fit.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "core/frame.h"
#include "core/huge_pages.h"
#include "parallel_chunks.h"

namespace cloudcurves {

void validate(const CubicFitOptions& o, const char* function) {
  const std::string f = function;
  if (o.min_neighbours < 3)
    throw Error(f + ": fit min_neighbours=" + std::to_string(o.min_neighbours) + " is below 3 (7 unknowns)");
  if (!(o.min_normal_cos >= 0 && o.min_normal_cos < 1))
    throw Error(f + ": fit min_normal_cos=" + format_number(o.min_normal_cos) + " is outside [0, 1)");
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PointCurvature failed(PointStatus status) {
  PointCurvature c;
  c.k1 = c.k2 = kNaN;
  c.d1 = c.d2 = Vec3f::Constant(kNaN);
  c.status = status;
  return c;
}

}  // namespace

PointCurvature fit_point_curvature(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals, std::size_t i,
                                   const std::uint32_t* nbrs, std::size_t count, const CubicFitOptions& options) {
  const Vec3f nf = normals[i];
  if (!nf.allFinite()) return failed(PointStatus::degenerate_normal);
  if (count < static_cast<std::size_t>(options.min_neighbours)) return failed(PointStatus::too_few_neighbours);

  // Orthonormal frame (u, v, w) with w = n.
  const Vec3d w = nf.cast<double>().normalized();
  const auto [u, v] = core_detail::tangent_frame(w);

  const Vec3f p = points[i];
  // Scale for conditioning: the distance of the last kept neighbour (the farthest, as rows are
  // nearest first); any positive scale gives the same curvatures in exact arithmetic.
  const double scale = (points[nbrs[count - 1]] - p).cast<double>().norm();
  if (!(scale > 0)) return failed(PointStatus::degenerate_fit);
  const double inv_scale = 1.0 / scale;

  // In scaled coordinates (U, V, W) = (u, v, w) / scale the unknowns are (A s, B s, C s, D s^2,
  // E s^2, F s^2, G s^2) and the slope equations are unchanged. The normal equations come from
  // monomial sums in registers (an indexed 7 x 7 update per row was 2x slower):
  //   position rows x = (U^2/2, U V, V^2/2, U^3, U^2 V, U V^2, V^3), right side W;
  //   slope rows    (U, V, 0, 3U^2, 2UV, V^2, 0) = -n_u/n_w and (0, U, V, 0, U^2, 2UV, 3V^2) = -n_v/n_w.
  double p40 = 0, p31 = 0, p22 = 0, p13 = 0, p04 = 0;                    // position: degree 4
  double p50 = 0, p41 = 0, p32 = 0, p23 = 0, p14 = 0, p05 = 0;           // degree 5
  double p60 = 0, p51 = 0, p42 = 0, p33 = 0, p24 = 0, p15 = 0, p06 = 0;  // degree 6
  double w20 = 0, w11 = 0, w02 = 0, w30 = 0, w21 = 0, w12 = 0, w03 = 0;  // W times degree 2, 3
  double q20 = 0, q11 = 0, q02 = 0, q30 = 0, q21 = 0, q12 = 0, q03 = 0;  // slope rows: degree 2, 3
  double q40 = 0, q31 = 0, q22 = 0, q13 = 0, q04 = 0;                    // degree 4
  double a10 = 0, a01 = 0, a20 = 0, a11 = 0, a02 = 0;                    // a = -n_u/n_w times U, V, ...
  double b10 = 0, b01 = 0, b20 = 0, b11 = 0, b02 = 0;                    // b = -n_v/n_w times ...
  int equations = 0;
  for (std::size_t m = 0; m < count; ++m) {
    const std::uint32_t j = nbrs[m];
    const Vec3d d = (points[j] - p).cast<double>() * inv_scale;
    const double U = d.dot(u), V = d.dot(v), W = d.dot(w);
    const double uu = U * U, uv = U * V, vv = V * V;
    const double u3 = uu * U, u2v = uu * V, uv2 = U * vv, v3 = vv * V;
    const double u4 = uu * uu, u3v = uu * uv, u2v2 = uu * vv, uv3 = uv * vv, v4 = vv * vv;
    p40 += u4, p31 += u3v, p22 += u2v2, p13 += uv3, p04 += v4;
    p50 += u4 * U, p41 += u4 * V, p32 += u2v2 * U, p23 += u2v2 * V, p14 += v4 * U, p05 += v4 * V;
    p60 += u4 * uu, p51 += u4 * uv, p42 += u4 * vv, p33 += u2v2 * uv, p24 += v4 * uu, p15 += v4 * uv, p06 += v4 * vv;
    w20 += W * uu, w11 += W * uv, w02 += W * vv, w30 += W * u3, w21 += W * u2v, w12 += W * uv2, w03 += W * v3;
    ++equations;
    const Vec3f qn = normals[j];
    if (!qn.allFinite()) continue;
    const Vec3d qd = qn.cast<double>();
    const double nw = qd.dot(w);
    if (!(nw > options.min_normal_cos)) continue;
    const double sa = -qd.dot(u) / nw, sb = -qd.dot(v) / nw;
    q20 += uu, q11 += uv, q02 += vv, q30 += u3, q21 += u2v, q12 += uv2, q03 += v3;
    q40 += u4, q31 += u3v, q22 += u2v2, q13 += uv3, q04 += v4;
    a10 += sa * U, a01 += sa * V, a20 += sa * uu, a11 += sa * uv, a02 += sa * vv;
    b10 += sb * U, b01 += sb * V, b20 += sb * uu, b11 += sb * uv, b02 += sb * vv;
    equations += 2;
  }
  if (equations < 7) return failed(PointStatus::degenerate_fit);
  // Lower triangle of the Gram matrix (position part + slope part) and the right-hand side.
  double L[7][7];
  L[0][0] = 0.25 * p40 + q20;
  L[1][0] = 0.5 * p31 + q11, L[1][1] = p22 + q20 + q02;
  L[2][0] = 0.25 * p22, L[2][1] = 0.5 * p13 + q11, L[2][2] = 0.25 * p04 + q02;
  L[3][0] = 0.5 * p50 + 3 * q30, L[3][1] = p41 + 3 * q21, L[3][2] = 0.5 * p32, L[3][3] = p60 + 9 * q40;
  L[4][0] = 0.5 * p41 + 2 * q21, L[4][1] = p32 + 2 * q12 + q30, L[4][2] = 0.5 * p23 + q21, L[4][3] = p51 + 6 * q31,
  L[4][4] = p42 + 4 * q22 + q40;
  L[5][0] = 0.5 * p32 + q12, L[5][1] = p23 + q03 + 2 * q21, L[5][2] = 0.5 * p14 + 2 * q12, L[5][3] = p42 + 3 * q22,
  L[5][4] = p33 + 2 * q13 + 2 * q31, L[5][5] = p24 + q04 + 4 * q22;
  L[6][0] = 0.5 * p23, L[6][1] = p14 + 3 * q12, L[6][2] = 0.5 * p05 + 3 * q03, L[6][3] = p33, L[6][4] = p24 + 3 * q22,
  L[6][5] = p15 + 6 * q13, L[6][6] = p06 + 9 * q04;
  const double rhs[7] = {0.5 * w20 + a10,      w11 + a01 + b10,      0.5 * w02 + b01,     w30 + 3 * a20,
                         w21 + 2 * a11 + b20, w12 + a02 + 2 * b11, w03 + 3 * b02};

  // LDL^T of the Gram matrix with the unknowns reordered (D, E, F, G, A, B, C), so that back
  // substitution stops after C, B, A; one division per pivot. A pivot that keeps less than 1e-10
  // of its column's own energy means the columns are (nearly) dependent: degenerate.
  static constexpr int kOrder[7] = {3, 4, 5, 6, 0, 1, 2};
  double M[7][7], y[7];
  for (int r = 0; r < 7; ++r) {
    y[r] = rhs[kOrder[r]];
    for (int c = 0; c <= r; ++c) {
      const int a = kOrder[r], b = kOrder[c];
      M[r][c] = a >= b ? L[a][b] : L[b][a];
    }
  }
  double inv_d[7];
  for (int c = 0; c < 7; ++c) {
    // Column c: M[r][c] holds L[r][c] * D[c] until scaled below; D[k] = M[k][k].
    double dc = M[c][c];
    for (int k = 0; k < c; ++k) dc -= M[c][k] * M[c][k] * M[k][k];
    if (!(M[c][c] > 0) || !(dc > 1e-10 * M[c][c])) return failed(PointStatus::degenerate_fit);
    for (int r = c + 1; r < 7; ++r) {
      double t = M[r][c];
      for (int k = 0; k < c; ++k) t -= M[r][k] * M[c][k] * M[k][k];
      M[r][c] = t;
    }
    M[c][c] = dc;
    inv_d[c] = 1.0 / dc;
    for (int r = c + 1; r < 7; ++r) M[r][c] *= inv_d[c];
  }
  for (int r = 0; r < 7; ++r)  // L z = y (unit lower triangle)
    for (int k = 0; k < r; ++k) y[r] -= M[r][k] * y[k];
  double x[7];
  for (int r = 6; r >= 4; --r) {  // L^T x = D^-1 z, only for C, B, A
    double t = y[r] * inv_d[r];
    for (int k = r + 1; k < 7; ++k) t -= M[k][r] * x[k];
    x[r] = t;
  }
  const double A = x[4] * inv_scale, B = x[5] * inv_scale, C = x[6] * inv_scale;
  if (!std::isfinite(A) || !std::isfinite(B) || !std::isfinite(C)) return failed(PointStatus::degenerate_fit);

  // Weingarten matrix [[A, B], [B, C]]: eigenvalues mean +- radius; convex bends to -w, so
  // k = -eigenvalue: k1 = -(mean - radius), with the eigenvector of the smaller eigenvalue,
  // (B, -(h + radius)) or (radius - h, -B) with h = (A - C) / 2, whichever is longer.
  const double mean = 0.5 * (A + C);
  const double h = 0.5 * (A - C);
  const double radius = std::sqrt(h * h + B * B);
  double e_u = 1, e_v = 0;  // umbilic: d1 = u
  if (radius > 0) {
    if (h >= 0) {
      e_u = B;
      e_v = -(h + radius);
    } else {
      e_u = radius - h;
      e_v = -B;
    }
    const double len = std::sqrt(e_u * e_u + e_v * e_v);
    e_u /= len;
    e_v /= len;
  }
  const Vec3d dir1 = e_u * u + e_v * v;
  PointCurvature out;
  out.k1 = static_cast<float>(radius - mean);
  out.k2 = static_cast<float>(-radius - mean);
  out.d1 = dir1.cast<float>();
  out.d2 = w.cross(dir1).cast<float>();
  out.status = PointStatus::ok;
  return out;
}

PrincipalCurvatures fit_curvature(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                                  const KeptNeighbours& kept, const CubicFitOptions& options,
                                  const ProgressFn& progress) {
  validate(options, "fit_curvature");
  const std::size_t n = points.size();
  if (normals.size() != n || kept.size() != n)
    throw Error("fit_curvature: " + std::to_string(n) + " points, " + std::to_string(normals.size()) + " normals and " +
                std::to_string(kept.size()) + " neighbour rows");
  PrincipalCurvatures out;
  core_detail::assign_large(out.k1, n);
  core_detail::assign_large(out.k2, n);
  core_detail::assign_large(out.d1, n, Vec3f(Vec3f::Zero()));
  core_detail::assign_large(out.d2, n, Vec3f(Vec3f::Zero()));
  core_detail::assign_large(out.status, n, PointStatus::ok);
  estimate_detail::for_chunks(n, progress, "curvature", [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const PointCurvature c = fit_point_curvature(points, normals, i, kept.row(i), kept.count(i), options);
      out.k1[i] = c.k1;
      out.k2[i] = c.k2;
      out.d1[i] = c.d1;
      out.d2[i] = c.d2;
      out.status[i] = c.status;
    }
  });
  return out;
}

}  // namespace cloudcurves
