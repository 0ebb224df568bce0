#pragma once
// Principal curvatures and directions by the local cubic fit of Goldfeather & Interrante (2004),
// method.md B.4: positions and normals of the kept neighbours, least squares, Weingarten matrix.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/selection.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudcurves {

enum class PointStatus : std::uint8_t {
  ok = 0,
  too_few_neighbours = 1,  // fewer kept neighbours than CubicFitOptions::min_neighbours
  degenerate_normal = 2,   // no tangent plane (collinear or coincident neighbourhood): NaN normal
  degenerate_fit = 3,      // the least-squares system is singular (e.g. too few usable equations)
};
const char* status_name(PointStatus status);  // "ok", "too-few-neighbours", ... (names.h)

struct CubicFitOptions {
  int min_neighbours = 3;       // fewer kept neighbours: too_few_neighbours (3 give 9 equations
                                // for the 7 unknowns)
  double min_normal_cos = 0.2;  // a neighbour's two normal equations are used only when its normal
                                // makes less than acos(0.2) = 78 degrees with p's (n_w > 0.2):
                                // -n_u/n_w blows up near 90 degrees; its position equation is
                                // always used
};

// Throws Error naming `function` for min_neighbours < 3 or min_normal_cos outside [0, 1).
void validate(const CubicFitOptions& options, const char* function);

struct PointCurvature {
  float k1 = 0, k2 = 0;             // 1/length, k1 >= k2, convex positive: a sphere of radius R
                                    // with outward normals has k1 = k2 = +1/R
  Vec3f d1 = Vec3f::Zero();         // unit principal direction of k1, in the tangent plane
  Vec3f d2 = Vec3f::Zero();         // unit principal direction of k2: d1 x d2 = n
  PointStatus status = PointStatus::ok;
};

// The fit at points[i] with unit normal normals[i] (the w axis of the local frame (u, v, w)) over
// the neighbours nbrs[0..count): for each neighbour q with normal (n_u, n_v, n_w) in the frame,
//   w = A/2 u^2 + B u v + C/2 v^2 + D u^3 + E u^2 v + F u v^2 + G v^3
//   -n_u / n_w = A u + B v + 3D u^2 + 2E u v + F v^2
//   -n_v / n_w = B u + C v + E u^2 + 2F u v + 3G v^2
// (the normal rows only where n_w > min_normal_cos), in coordinates scaled by the distance of the
// last neighbour (the farthest when nbrs is nearest first) for conditioning, solved by LDL^T on
// the 7 x 7 normal equations in double. k1, k2 are minus
// the eigenvalues of [[A, B], [B, C]] (w is along the outward normal, so a convex surface bends to
// -w). A failed point gets NaN curvatures and directions and its status; an exact umbilic (k1 = k2)
// gets the frame's u and v as directions.
PointCurvature fit_point_curvature(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                                   std::size_t i, const std::uint32_t* nbrs, std::size_t count,
                                   const CubicFitOptions& options = {});

struct PrincipalCurvatures {
  std::vector<float> k1, k2;         // per point; NaN where status is not ok
  std::vector<Vec3f> d1, d2;         // per point; NaN where status is not ok
  std::vector<PointStatus> status;
};

// fit_point_curvature at every point over its kept neighbours. `normals` must be oriented
// (orient_normals) for the signs to mean convex/concave. Parallel; the result does not depend on
// the thread count. Throws Error for arrays of different sizes or bad options.
PrincipalCurvatures fit_curvature(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                                  const KeptNeighbours& kept, const CubicFitOptions& options = {},
                                  const ProgressFn& progress = {});

}  // namespace cloudcurves
