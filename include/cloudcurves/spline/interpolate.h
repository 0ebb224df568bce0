#pragma once
// Global curve interpolation (Piegl & Tiller, The NURBS Book, 9.2.1, algorithm A9.1): the clamped
// B-spline of degree p through points Q_0..Q_n at chord-length parameters, with averaged knots.
// Used for the digital curves of method.md A.7 (the design vertices and their projection directions)
// and for writing drawn polylines as true splines.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/spline/bspline.h>

#include <vector>

namespace cloudcurves {

// Chord-length parameters (P&T eq. 9.5): u_0 = 0, u_n = 1, u_k - u_k-1 proportional to
// |Q_k - Q_k-1|. Throws Error (naming `function` and the index) for fewer than 2 points, a
// non-finite point or two equal consecutive points (a zero chord, which would repeat a parameter).
std::vector<double> chord_length_parameters(const std::vector<Vec3d>& points,
                                            const char* function = "chord_length_parameters");

// The averaged knot vector (P&T eq. 9.8) for n + 1 = params.size() parameters and degree p
// (1 <= p <= n): p + 1 copies of params.front(), u_{j+p} = mean(params[j .. j+p-1]) for
// j = 1..n-p, p + 1 copies of params.back(). Throws Error for a bad degree or parameters that
// are not finite and strictly increasing.
std::vector<double> averaged_knots(const std::vector<double>& params, int degree);

struct CurveInterpolation {
  BSplineCurve curve;           // C(params[k]) = points[k]
  std::vector<double> params;   // the parameter of each point, params.front() = curve.start()
};

// The interpolating B-spline through `points` (cloud units), degree min(degree, points - 1): two
// points give the straight segment (degree 1), three a parabola (degree 2), four or more the
// requested degree (default cubic). Chord-length parameters on [0, 1], averaged knots; the
// collocation system is banded and solved in O(n p^2). Throws Error for fewer than 2 points,
// a non-finite point, equal consecutive points or a degree outside 1..kMaxSplineDegree.
CurveInterpolation interpolate_curve(const std::vector<Vec3d>& points, int degree = 3);

// The same with given parameters (finite, strictly increasing; the domain becomes
// [params.front(), params.back()]) and averaged knots. The degree is reduced to
// min(degree, points - 1) as above. Throws Error as above and for params.size() != points.size().
BSplineCurve interpolate_curve(const std::vector<Vec3d>& points, const std::vector<double>& params, int degree = 3);

// Interpolates projection directions by the same scheme: each direction is normalised, then the
// unit vectors are interpolated at `params` (normally the parameters of the positions they belong
// to, so that direction k is reached where point k is). Evaluate with evaluate_direction, which
// normalises. Throws Error for a zero or non-finite direction and as interpolate_curve.
BSplineCurve interpolate_directions(const std::vector<Vec3d>& directions, const std::vector<double>& params,
                                    int degree = 3);

}  // namespace cloudcurves
