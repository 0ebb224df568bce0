#include "corner_profile.h"

#include <cloudcurves/core/median.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cloudcurves::features_detail {

namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

struct Line2 {
  Vec2 point = Vec2::Zero(), direction = Vec2::UnitX();
};

// The total-least-squares line of `points`; false for fewer than 3.
bool fit_line(const std::vector<Vec2>& points, Line2& out) {
  if (points.size() < 3) return false;
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec2& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  out.point = mean;
  out.direction = eig.eigenvectors().col(1);
  return out.direction.allFinite();
}

bool intersect(const Line2& a, const Line2& b, Vec2& at) {
  const double det = cross(a.direction, b.direction);
  if (!(std::abs(det) > 1e-6)) return false;
  const double s = cross(b.point - a.point, b.direction) / det;
  at = a.point + s * a.direction;
  return at.allFinite();
}

double to_ray2(const Vec2& p, const Vec2& origin, const Vec2& direction) {
  const double t = std::max(0.0, (p - origin).dot(direction));
  return (p - origin - t * direction).squaredNorm();
}

double to_segment2(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - a - t * ab).squaredNorm();
}

// A flank's direction away from its corner: the fitted line's, turned towards its points.
Vec2 away_from(const Line2& flank, const Vec2& corner) {
  return (flank.point - corner).dot(flank.direction) >= 0 ? flank.direction : Vec2(-flank.direction);
}

// Signed turn from `in` to `out`, degrees, positive clockwise (convex with h up).
double turn_deg(const Vec2& in, const Vec2& out) { return std::atan2(-cross(in, out), in.dot(out)) * 180 / M_PI; }

constexpr double kMaxTurnDeg = 150;

// The sum over `points` of min(distance2(model, p), clip2): what a model leaves unexplained, each
// point counting at most the clip (another face in the window).
template <class Model, class Distance2>
double clipped_misfit(const std::vector<Vec2>& points, const Model& model, Distance2 distance2, double clip2,
                      double stop = std::numeric_limits<double>::infinity()) {
  double sum = 0;
  for (const Vec2& p : points) {
    int piece = 0;
    sum += std::min(distance2(model, p, piece), clip2);
    if (sum >= stop) break;  // already worse than the best so far
  }
  return sum;
}

struct Pair {
  Vec2 left = Vec2::Zero(), right = Vec2::Zero(), left_dir = Vec2::Zero(), right_dir = Vec2::Zero();
  double misfit = std::numeric_limits<double>::infinity();
};

double pair_distance2(const Pair& s, const Vec2& p, int& piece) {
  const double d[3] = {to_ray2(p, s.left, s.left_dir), to_segment2(p, s.left, s.right), to_ray2(p, s.right, s.right_dir)};
  piece = static_cast<int>(std::min_element(d, d + 3) - d);
  return d[piece];
}

Pair refine_pair(const std::vector<Vec2>& points, Pair s, double clip2, int rounds) {
  std::vector<Vec2> groups[3];
  for (int round = 0; round < rounds; ++round) {
    for (auto& g : groups) g.clear();
    for (const Vec2& p : points) {
      int piece = 0;
      if (pair_distance2(s, p, piece) < clip2) groups[piece].push_back(p);
    }
    Line2 left, flat, right;
    if (!fit_line(groups[0], left) || !fit_line(groups[1], flat) || !fit_line(groups[2], right)) return {};
    Pair next;
    if (!intersect(flat, left, next.left) || !intersect(flat, right, next.right)) return {};
    if (!(next.left.x() < next.right.x())) return {};
    next.left_dir = away_from(left, next.left);
    next.right_dir = away_from(right, next.right);
    // A flank folded back over the flat (a turn near 180 degrees) is no profile.
    const Vec2 flat_dir = (next.right - next.left).normalized();
    if (!(std::abs(turn_deg(-next.left_dir, flat_dir)) < kMaxTurnDeg && std::abs(turn_deg(flat_dir, next.right_dir)) < kMaxTurnDeg))
      return {};
    const double moved = (next.left - s.left).norm() + (next.right - s.right).norm();
    s = next;
    if (moved < 1e-4) break;
  }
  s.misfit = clipped_misfit(points, s, pair_distance2, clip2);
  return s;
}

struct Single {
  Vec2 corner = Vec2::Zero(), left_dir = Vec2::Zero(), right_dir = Vec2::Zero();
  double misfit = std::numeric_limits<double>::infinity();
};

double single_distance2(const Single& s, const Vec2& p, int& piece) {
  const double l = to_ray2(p, s.corner, s.left_dir), r = to_ray2(p, s.corner, s.right_dir);
  piece = l <= r ? 0 : 1;
  return std::min(l, r);
}

Single refine_single(const std::vector<Vec2>& points, Single s, double clip2, int rounds) {
  std::vector<Vec2> groups[2];
  for (int round = 0; round < rounds; ++round) {
    for (auto& g : groups) g.clear();
    for (const Vec2& p : points) {
      int piece = 0;
      if (single_distance2(s, p, piece) < clip2) groups[piece].push_back(p);
    }
    Line2 left, right;
    if (!fit_line(groups[0], left) || !fit_line(groups[1], right)) break;
    Single next;
    if (!intersect(left, right, next.corner)) break;  // parallel flanks: no single corner fits better
    next.left_dir = away_from(left, next.corner);
    next.right_dir = away_from(right, next.corner);
    const double moved = (next.corner - s.corner).norm();
    s = next;
    if (moved < 1e-4) break;
  }
  s.misfit = clipped_misfit(points, s, single_distance2, clip2);
  return s;
}

// A round instead of the pair: two flank lines joined by the circular arc tangent to both, its
// centre on their bisector (the midline of parallel flanks) at the offset that fits best (a grid
// of quarter spacings out to 3 half-widths); the flanks refitted, from the pair's, to the points
// nearer to them than to the arc. The least squared misfit (clipped).
struct Round {
  Vec2 tl = Vec2::Zero(), tr = Vec2::Zero(), dl = Vec2::Zero(), dr = Vec2::Zero(), centre = Vec2::Zero();
  double rho = 0, misfit = std::numeric_limits<double>::infinity();
};

double round_distance2(const Round& r, const Vec2& p, int& piece) {
  const Vec2 v = p - r.centre, a = r.tl - r.centre, b = r.tr - r.centre;
  const double l = to_ray2(p, r.tl, r.dl), rr = to_ray2(p, r.tr, r.dr);
  double d = std::min(l, rr);
  piece = l <= rr ? 0 : 2;
  if (cross(a, v) <= 0 && cross(v, b) <= 0) {
    const double arc = (v.norm() - r.rho) * (v.norm() - r.rho);
    if (arc < d) {
      d = arc;
      piece = 1;
    }
  }
  return d;
}

// The best round between flank lines `left` and `right` (directions away from the flat).
Round best_round(const std::vector<Vec2>& points, const Line2& left, const Line2& right, double clip2, double half_width) {
  const Vec2 dl = left.direction, dr = right.direction;
  Vec2 origin, along;
  if (intersect(left, right, origin)) {
    along = (-dl - dr).normalized();
    if (!along.allFinite()) return {};
    if ((0.5 * (left.point + right.point) - origin).dot(along) < 0) along = -along;
  } else {
    origin = 0.5 * (left.point + right.point);
    along = -dl;
  }
  const Vec2 normal_l(-dl.y(), dl.x());
  Round best;
  const int steps = static_cast<int>(std::ceil(12 * half_width));  // offsets up to 3 x half_width
  for (int k = -steps; k <= steps; ++k) {
    Round r;
    r.centre = origin + (0.25 * k) * along;
    r.rho = std::abs((r.centre - left.point).dot(normal_l));
    if (!(r.rho > 1e-3) || r.rho > 2 * half_width) continue;
    r.dl = dl;
    r.dr = dr;
    r.tl = left.point + (r.centre - left.point).dot(dl) * dl;
    r.tr = right.point + (r.centre - right.point).dot(dr) * dr;
    r.misfit = clipped_misfit(points, r, round_distance2, clip2, best.misfit);
    if (r.misfit < best.misfit) best = r;
  }
  return best;
}

}  // namespace

double round_misfit(const std::vector<Eigen::Vector2d>& points, const CornerFit& pair, double half_width, double clip) {
  if (!pair.found) return std::numeric_limits<double>::infinity();
  const double clip2 = clip * clip;
  Line2 left{pair.left, pair.left_flank}, right{pair.right, pair.right_flank};
  Round r = best_round(points, left, right, clip2, half_width);
  std::vector<Vec2> groups[2];
  for (int round = 0; round < 6 && std::isfinite(r.misfit); ++round) {
    groups[0].clear();
    groups[1].clear();
    for (const Vec2& p : points) {
      int piece = 0;
      if (round_distance2(r, p, piece) < clip2 && piece != 1) groups[piece / 2].push_back(p);
    }
    Line2 l, rr;
    if (!fit_line(groups[0], l) || !fit_line(groups[1], rr)) break;
    // Keep each flank's direction away from the flat.
    if (l.direction.dot(left.direction) < 0) l.direction = -l.direction;
    if (rr.direction.dot(right.direction) < 0) rr.direction = -rr.direction;
    const Round next = best_round(points, l, rr, clip2, half_width);
    if (!(next.misfit < r.misfit)) break;
    r = next;
    left = l;
    right = rr;
  }
  return r.misfit;
}

namespace {

// The median height of the points within half_band of the line point (0 for none).
double median_height_near(const std::vector<Vec2>& points, double half_band) {
  std::vector<double> h;
  for (const Vec2& p : points)
    if (std::abs(p.x()) <= half_band) h.push_back(p.y());
  return h.empty() ? 0 : upper_median(h);
}

}  // namespace

CornerFit fit_corners(const std::vector<Eigen::Vector2d>& points, double half_width, double clip) {
  CornerFit out;
  if (points.size() < 16 || !(half_width > 2) || !(clip > 0)) return out;
  const double clip2 = clip * clip, top = median_height_near(points, 1.5);
  const Vec2 down(0, -1);
  // Starts: corners on a coarse grid either side (or one at the line point), at most the
  // half-width apart, the flat through the line point or at the median height beside it, the
  // flanks falling square to it; the best after a few rounds is refined to convergence.
  const double offsets[] = {0, 1.5, 2.5, 3.5, 5, 7, 10};
  Pair best;
  for (const double height : {0.0, top}) {
    if (height != 0 && std::abs(top) < 0.5) continue;  // the same starts again
    for (double l : offsets)
      for (double r : offsets) {
        if (l + r > half_width || l + r < 1.5) continue;
        const Pair start{Vec2(-l, height), Vec2(r, height), down, down};
        const Pair f = refine_pair(points, start, clip2, 4);
        if (f.misfit < best.misfit) best = f;
      }
  }
  if (!std::isfinite(best.misfit)) return out;
  best = refine_pair(points, best, clip2, 30);
  if (!std::isfinite(best.misfit)) return out;
  Single one;
  for (double k = -2; k <= 2; k += 1) {
    const Single start{Vec2(k, top), Vec2(-1, -1).normalized(), Vec2(1, -1).normalized()};
    const Single f = refine_single(points, start, clip2, 30);
    if (f.misfit < one.misfit) one = f;
  }
  if (!std::isfinite(one.misfit)) return out;
  const Vec2 flat = (best.right - best.left).normalized();
  out.found = true;
  out.left = best.left;
  out.right = best.right;
  out.left_turn_deg = turn_deg(-best.left_dir, flat);
  out.right_turn_deg = turn_deg(flat, best.right_dir);
  out.one_misfit = one.misfit;
  out.two_misfit = best.misfit;
  out.left_flank = best.left_dir;
  out.right_flank = best.right_dir;
  return out;
}

}  // namespace cloudcurves::features_detail
