#pragma once
// Non-rational B-spline curves in 3D (Piegl & Tiller, The NURBS Book, chapters 2-3): a plain
// struct of degree, knots and control points, evaluated by de Boor's algorithm. The curves made
// by this library are clamped (the first and last degree + 1 knots are equal), so they start at
// the first control point and end at the last; evaluation also accepts unclamped knot vectors.
#include <cloudcurves/core/cloud.h>

#include <cstddef>
#include <vector>

namespace cloudcurves {

// Degrees above this are refused (evaluation keeps its work arrays on the stack).
inline constexpr int kMaxSplineDegree = 15;

struct BSplineCurve {
  int degree = 3;                 // p, 1..kMaxSplineDegree
  std::vector<double> knots;      // non-decreasing, control.size() + degree + 1 values
  std::vector<Vec3d> control;     // at least degree + 1 points (cloud local frame for drawn curves)

  // Parameter domain [knots[p], knots[size - p - 1]].
  double start() const { return knots[static_cast<std::size_t>(degree)]; }
  double end() const { return knots[knots.size() - 1 - static_cast<std::size_t>(degree)]; }
  bool empty() const { return control.empty(); }
};

// Throws Error naming `function` when the degree is outside 1..kMaxSplineDegree, the sizes do not
// match, the knots decrease or the domain is empty, or a knot or control point is not finite.
void validate(const BSplineCurve& curve, const char* function);

// The knot span index s with knots[s] <= u < knots[s+1] (P&T A2.1), s in [p, n]; u is clamped to
// the domain and u = end() gives the last non-empty span. `curve` must be valid (not checked).
std::size_t find_span(const BSplineCurve& curve, double u);

// The p + 1 non-zero basis functions N_{s-p..s, p}(u) of span s (P&T A2.2), written to out[0..p].
void basis_functions(const std::vector<double>& knots, int degree, std::size_t span, double u, double* out);

// The same functions and their derivatives up to `order` (P&T A2.3), 0 <= order <= degree:
// out[k * (degree + 1) + j] is d^k/du^k N_{s-p+j, p}(u). u is not clamped (outside the span the
// span's polynomial piece continues). Arguments are not checked.
void basis_derivatives(const std::vector<double>& knots, int degree, std::size_t span, double u, int order,
                       double* out);

// C(u) by de Boor's algorithm; u is clamped to the domain. `curve` must be valid (not checked:
// call validate once for curves from outside).
Vec3d evaluate(const BSplineCurve& curve, double u);

// C(u) and its derivatives d^k C / du^k for k = 0..order (P&T A2.3 and A3.2); entries above the
// degree are zero. u is clamped to the domain. Throws Error for a negative order.
std::vector<Vec3d> derivatives(const BSplineCurve& curve, double u, int order);

// C'(u): derivatives(curve, u, 1)[1] without the allocation.
Vec3d tangent(const BSplineCurve& curve, double u);

// Evaluates a curve whose control points are directions (interpolate_directions) and normalises
// the result: a unit vector, or NaN where the interpolated vector vanishes (|C(u)| below 1e-12).
Vec3d evaluate_direction(const BSplineCurve& curve, double u);

}  // namespace cloudcurves
