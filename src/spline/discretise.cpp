// Adaptive curve discretisation (see spline/discretise.h).
#include <cloudcurves/spline/discretise.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves {

namespace {

struct Sample {
  double u;
  Vec3d point, tangent;
};

double distance_to_segment(const Vec3d& x, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((x - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (x - (a + t * ab)).norm();
}

Sample sample_at(const BSplineCurve& curve, double u) {
  const std::vector<Vec3d> d = derivatives(curve, u, 1);
  return {u, d[0], d[1]};
}

void require(bool ok, const char* name, double value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << "discretise: options." << name << "=" << value << " " << what;
  throw Error(msg.str());
}

}  // namespace

CurveDiscretisation discretise(const BSplineCurve& curve, const DiscretiseOptions& options,
                               const std::vector<double>& breakpoints) {
  validate(curve, "discretise");
  require(options.tolerance > 0 && std::isfinite(options.tolerance), "tolerance", options.tolerance,
          "must be positive and finite");
  require(options.max_segment_length > 0 && !std::isnan(options.max_segment_length), "max_segment_length",
          options.max_segment_length, "must be positive");
  require(options.max_turn_deg > 0 && options.max_turn_deg <= 180, "max_turn_deg", options.max_turn_deg,
          "must be in (0, 180]");
  require(options.initial_pieces >= 1, "initial_pieces", options.initial_pieces, "must be at least 1");
  require(options.max_depth >= 0, "max_depth", options.max_depth, "must not be negative");
  require(options.max_points >= 2, "max_points", static_cast<double>(options.max_points), "must be at least 2");

  // Initial breaks: the breakpoints and the distinct knots inside the domain. A knot that only
  // rounding separates from a breakpoint (averaged knots of evenly spaced parameters equal them)
  // would make a sliver interval of near-duplicate nodes: knots that close to a break are dropped,
  // breakpoints are kept exactly (callers find their nodes by equality).
  const double u0 = curve.start(), u1 = curve.end();
  const double merge = 1e-9 * (u1 - u0);
  std::vector<double> breaks{u0, u1};
  for (double b : breakpoints)
    if (b > u0 && b < u1) breaks.push_back(b);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  const std::size_t fixed_breaks = breaks.size();
  for (double k : curve.knots) {
    if (!(k > u0 && k < u1)) continue;
    const auto it = std::lower_bound(breaks.begin(), breaks.begin() + static_cast<std::ptrdiff_t>(fixed_breaks), k);
    const bool near_next = it != breaks.begin() + static_cast<std::ptrdiff_t>(fixed_breaks) && *it - k <= merge;
    const bool near_prev = it != breaks.begin() && k - *(it - 1) <= merge;
    if (!near_next && !near_prev) breaks.push_back(k);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());

  const double cos_turn = std::cos(options.max_turn_deg * M_PI / 180.0);
  const bool turn_test = options.max_turn_deg < 180;
  const double tol = options.tolerance;

  CurveDiscretisation out;
  // Whether [a, b] must be split.
  const auto needs_split = [&](const Sample& a, const Sample& b) {
    const double chord = (b.point - a.point).norm();
    if (chord > options.max_segment_length) return true;
    const double du = b.u - a.u;
    const Vec3d q1 = evaluate(curve, a.u + 0.25 * du), q2 = evaluate(curve, a.u + 0.5 * du),
                q3 = evaluate(curve, a.u + 0.75 * du);
    if (distance_to_segment(q1, a.point, b.point) > tol || distance_to_segment(q2, a.point, b.point) > tol ||
        distance_to_segment(q3, a.point, b.point) > tol)
      return true;
    if (turn_test) {
      // The sampled length bounds how much a loop or cusp inside the piece can matter.
      const double length = (q1 - a.point).norm() + (q2 - q1).norm() + (q3 - q2).norm() + (b.point - q3).norm();
      if (length > tol) {
        const double ta = a.tangent.norm(), tb = b.tangent.norm();
        if (!(ta > 0) || !(tb > 0)) return true;  // a cusp at an end
        if (a.tangent.dot(b.tangent) < cos_turn * ta * tb) return true;
      }
    }
    return false;
  };

  struct Piece {
    Sample a, b;
    int depth;
  };
  std::vector<Piece> stack;
  out.params.push_back(u0);
  out.points.push_back(evaluate(curve, u0));
  const int pieces = options.initial_pieces;
  // Output points the initial pieces not yet processed will add at least: the cap leaves room
  // for them.
  std::size_t remaining = (breaks.size() - 1) * static_cast<std::size_t>(pieces);
  for (std::size_t s = 0; s + 1 < breaks.size(); ++s) {
    const double a = breaks[s], b = breaks[s + 1];
    Sample left = sample_at(curve, a);
    for (int k = 1; k <= pieces; ++k) {
      const double u = k == pieces ? b : a + (b - a) * k / pieces;
      const Sample right = sample_at(curve, u);
      // Depth first, left half first: points come out in parameter order.
      stack.push_back({left, right, 0});
      --remaining;
      while (!stack.empty()) {
        const Piece piece = stack.back();
        stack.pop_back();
        const bool want = needs_split(piece.a, piece.b);
        // After a split: the points so far, 2 for this piece, 1 per pending piece.
        if (want && piece.depth < options.max_depth &&
            out.points.size() + 2 + stack.size() + remaining <= options.max_points) {
          const Sample mid = sample_at(curve, 0.5 * (piece.a.u + piece.b.u));
          stack.push_back({mid, piece.b, piece.depth + 1});
          stack.push_back({piece.a, mid, piece.depth + 1});
          continue;
        }
        if (want) out.capped = true;
        out.params.push_back(piece.b.u);
        out.points.push_back(piece.b.point);
      }
      left = right;
    }
  }
  return out;
}

}  // namespace cloudcurves
