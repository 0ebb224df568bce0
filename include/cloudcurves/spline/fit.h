#pragma once
// Least-squares curve approximation with the end points interpolated (Piegl & Tiller, The NURBS
// Book, 9.4.1, algorithm A9.7): the clamped B-spline with a given number of control points that
// minimises sum_k |Q_k - C(u_k)|^2 over the interior points while C(u_0) = Q_0 and C(u_m) = Q_m
// exactly. For smoothing extracted feature lines (method.md B.8): branches stay joined at their ends.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/spline/bspline.h>

#include <cstddef>
#include <vector>

namespace cloudcurves {

struct CurveFit {
  BSplineCurve curve;
  std::vector<double> params;  // u_k of each data point (given or chord length)
  double max_error = 0;        // max_k |Q_k - C(u_k)|, cloud units
  double rms_error = 0;        // sqrt(mean_k |Q_k - C(u_k)|^2)
};

// Fits `control_points` (n + 1) control points of degree min(degree, n) to the m + 1 = points.size()
// points at `params` (finite, strictly increasing; domain [params.front(), params.back()]). Knots
// by P&T eq. 9.68-9.69, which put at least one parameter in every knot span so that the normal
// equations N^T N P = R (banded, symmetric positive definite) are regular; solved in O(m p + n p^2).
// control_points == points gives exactly interpolate_curve's result (averaged knots), the one
// curve through every point; control_points == 2 the straight segment Q_0 Q_m.
// Throws Error for fewer than 2 points, a non-finite point, params.size() != points.size(),
// parameters that do not increase, control_points outside 2..points.size(), or a degree outside
// 1..kMaxSplineDegree.
CurveFit fit_curve(const std::vector<Vec3d>& points, const std::vector<double>& params, std::size_t control_points,
                   int degree = 3);

// The same with chord-length parameters on [0, 1] (equal consecutive points are an Error).
CurveFit fit_curve(const std::vector<Vec3d>& points, std::size_t control_points, int degree = 3);

}  // namespace cloudcurves
