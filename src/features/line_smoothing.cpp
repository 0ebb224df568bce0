#include "line_smoothing.h"

#include <cloudcurves/spline/fit.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace cloudcurves::features_detail {

namespace {

// The point at arc length `s` along the polyline with cumulative lengths `arc`.
Vec3d point_at(const std::vector<Vec3d>& q, const std::vector<double>& arc, double s) {
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  if (it == arc.begin()) return q.front();
  if (it == arc.end()) return q.back();
  const std::size_t k = static_cast<std::size_t>(it - arc.begin());
  const double len = arc[k] - arc[k - 1];
  return len > 0 ? Vec3d(q[k - 1] + (q[k] - q[k - 1]) * ((s - arc[k - 1]) / len)) : q[k];
}

double angle_deg(const Vec3d& a, const Vec3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0) || !(nb > 0)) return 0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180 / M_PI;
}

// The straight line (point, unit direction) fitted to q[first, last) by PCA, and the RMS distance
// of those points from it; false for fewer than two points or no extent.
bool fit_line(const std::vector<Vec3d>& q, std::size_t first, std::size_t last, Vec3d& at, Vec3d& direction,
              double& rms) {
  if (last < first + 2) return false;
  Vec3d mean = Vec3d::Zero();
  for (std::size_t k = first; k < last; ++k) mean += q[k];
  mean /= static_cast<double>(last - first);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = first; k < last; ++k) cov += (q[k] - mean) * (q[k] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (!(eig.eigenvalues()(2) > 0)) return false;
  at = mean;
  direction = eig.eigenvectors().col(2);
  rms = std::sqrt(std::max(0.0, eig.eigenvalues()(0) + eig.eigenvalues()(1)) / static_cast<double>(last - first));
  return true;
}

// Corner k between the candidates `before` and `after`: where the lines fitted to the runs either
// side meet (the middle of their closest points, when they come within a quarter window of each
// other and of q[k]; else q[k] itself). False when a run is not straight (its points farther than
// `max_rms` from its line, RMS): a bend of a curved or wavering line, not two creases meeting.
bool corner_point(const std::vector<Vec3d>& q, const std::vector<double>& arc, std::size_t before, std::size_t k,
                  std::size_t after, double window, double max_rms, Vec3d& corner) {
  corner = q[k];
  // Runs of up to 3 windows, but at least two points, not counting q[k] itself (it may lie on
  // either crease).
  std::size_t first = k;
  while (first > before && (first + 2 > k || arc[k] - arc[first - 1] <= 3 * window)) --first;
  std::size_t last = k + 1;
  while (last <= after && (last < k + 3 || arc[last] - arc[k] <= 3 * window)) ++last;
  // A side of one point is a straight segment; of more, straight when they lie on their line.
  Vec3d p1, d1, p2, d2;
  double rms1 = 0, rms2 = 0;
  const bool line1 = fit_line(q, first, k, p1, d1, rms1), line2 = fit_line(q, k + 1, last, p2, d2, rms2);
  if (max_rms > 0 && (rms1 > max_rms || rms2 > max_rms)) return false;
  const bool lines = line1 && line2;
  if (!lines) return true;
  const double b = d1.dot(d2), det = 1 - b * b;
  if (det < 1e-6) return true;
  const Vec3d r = p1 - p2;
  const double t = (b * d2.dot(r) - d1.dot(r)) / det, u = (d2.dot(r) - b * d1.dot(r)) / det;
  const Vec3d c1 = p1 + t * d1, c2 = p2 + u * d2, c = 0.5 * (c1 + c2);
  if ((c1 - c2).norm() <= 0.25 * window && (c - q[k]).norm() <= window && c.allFinite()) corner = c;
  return true;
}

// Fills `out` with `segments` + 1 evaluations of `curve`, uniform in its parameter, skipping the
// first when `skip_first` (the previous run's last).
void sample(const BSplineCurve& curve, std::size_t segments, bool skip_first, std::vector<Vec3d>& out) {
  for (std::size_t k = skip_first ? 1 : 0; k <= segments; ++k)
    out.push_back(evaluate(curve, curve.start() + (curve.end() - curve.start()) * static_cast<double>(k) / static_cast<double>(segments)));
}

std::size_t control_count(std::size_t points, double points_per_control) {
  return std::max<std::size_t>(
      2, std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(static_cast<double>(points) / points_per_control)),
                                 std::min<std::size_t>(4, points), points));
}

}  // namespace

std::vector<Corner> find_corners(const std::vector<Vec3d>& q, const LineCorners& c) {
  std::vector<Corner> out;
  if (!(c.window > 0) || q.size() < 3) return out;
  std::vector<double> arc(q.size(), 0.0);
  for (std::size_t k = 1; k < q.size(); ++k) arc[k] = arc[k - 1] + (q[k] - q[k - 1]).norm();
  std::vector<double> turn(q.size(), 0.0);
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    if (arc[k] < c.window || arc[k] > arc.back() - c.window) continue;
    const Vec3d back = point_at(q, arc, arc[k] - c.window), ahead = point_at(q, arc, arc[k] + c.window);
    turn[k] = angle_deg(q[k] - back, ahead - q[k]);
    if (c.min_offset > 0) {
      const Vec3d chord = ahead - back;
      const double t = chord.squaredNorm() > 0 ? std::clamp((q[k] - back).dot(chord) / chord.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((back + t * chord - q[k]).norm() < c.min_offset) turn[k] = 0;
    }
  }
  std::vector<std::size_t> candidates;
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    if (turn[k] < c.min_turn_deg) continue;
    bool most = true;  // the largest turn within a window (the earlier one on a tie)
    for (std::size_t j = k; j-- > 0 && arc[k] - arc[j] < c.window;)
      if (turn[j] >= turn[k]) most = false;
    for (std::size_t j = k + 1; j < q.size() && arc[j] - arc[k] < c.window; ++j)
      if (turn[j] > turn[k]) most = false;
    if (most) candidates.push_back(k);
  }
  for (std::size_t a = 0; a < candidates.size(); ++a) {
    const std::size_t before = a == 0 ? 0 : candidates[a - 1];
    const std::size_t after = a + 1 == candidates.size() ? q.size() - 1 : candidates[a + 1];
    Corner corner{candidates[a], q[candidates[a]]};
    if (corner_point(q, arc, before, candidates[a], after, c.window, c.max_straight_rms * c.window, corner.at))
      out.push_back(corner);
  }
  return out;
}

SmoothedLine smooth_line(const std::vector<Vec3d>& points, double points_per_control, const LineCorners& corners) {
  SmoothedLine out;
  // Equal consecutive points cannot be chord-length parametrised.
  std::vector<Vec3d> q;
  for (const Vec3d& p : points)
    if (q.empty() || (p - q.back()).norm() > 0) q.push_back(p);
  if (q.size() < 2) {
    out.polyline = points;
    return out;
  }
  const std::size_t samples = std::max<std::size_t>(2 * q.size(), 8);
  const std::vector<Corner> at = find_corners(q, corners);
  if (at.empty()) {
    const CurveFit fit = fit_curve(q, control_count(q.size(), points_per_control), 3);
    out.spline = fit.curve;
    sample(fit.curve, samples, false, out.polyline);
    return out;
  }
  out.corners = at.size();
  // The runs between corners, each ending on the corner point where the creases' lines meet.
  std::vector<std::size_t> bounds{0};
  std::vector<Vec3d> ends{q.front()};
  for (const Corner& c : at) {
    bounds.push_back(c.index);
    ends.push_back(c.at);
  }
  bounds.push_back(q.size() - 1);
  ends.push_back(q.back());
  std::vector<BSplineCurve> runs;
  std::vector<double> lengths;
  for (std::size_t r = 0; r + 1 < bounds.size(); ++r) {
    std::vector<Vec3d> run{ends[r]};
    for (std::size_t k = bounds[r] + 1; k < bounds[r + 1]; ++k) run.push_back(q[k]);
    run.push_back(ends[r + 1]);
    run.erase(std::unique(run.begin(), run.end(), [](const Vec3d& x, const Vec3d& y) { return (x - y).norm() == 0; }),
              run.end());
    if (run.size() < 2) return smooth_line(q, points_per_control, LineCorners{});  // corners met: no runs
    // Too few points for a cubic: the chords' midpoints join them (a straight run stays straight).
    while (run.size() < 4) {
      std::size_t longest = 0;
      for (std::size_t k = 1; k + 1 < run.size(); ++k)
        if ((run[k + 1] - run[k]).squaredNorm() > (run[longest + 1] - run[longest]).squaredNorm()) longest = k;
      run.insert(run.begin() + static_cast<std::ptrdiff_t>(longest + 1), 0.5 * (run[longest] + run[longest + 1]));
    }
    double length = 0;
    for (std::size_t k = 1; k < run.size(); ++k) length += (run[k] - run[k - 1]).norm();
    runs.push_back(fit_curve(run, control_count(run.size(), points_per_control), 3).curve);
    lengths.push_back(length);
  }
  // One B-spline: run r on [a_r, a_r+1] by its share of the length; at each joint the two end
  // knots of multiplicity 4 become one of multiplicity 3, and the shared end point one control.
  double total = 0;
  for (double l : lengths) total += l;
  BSplineCurve& s = out.spline;
  s.degree = 3;
  double a = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const BSplineCurve& c = runs[r];
    const double b = r + 1 == runs.size() ? 1.0 : a + lengths[r] / total;
    const auto map = [&](double u) { return a + (b - a) * (u - c.start()) / (c.end() - c.start()); };
    const std::size_t first_knot = r == 0 ? 0 : 4, last_knot = r + 1 == runs.size() ? c.knots.size() : c.knots.size() - 1;
    for (std::size_t k = first_knot; k < last_knot; ++k) s.knots.push_back(map(c.knots[k]));
    s.control.insert(s.control.end(), c.control.begin() + (r == 0 ? 0 : 1), c.control.end());
    const std::size_t segments = std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(static_cast<double>(samples) * lengths[r] / total)));
    sample(c, segments, r > 0, out.polyline);
    a = b;
  }
  // Clamp the last knots exactly (rounding in the mapping).
  for (std::size_t k = s.knots.size() - 4; k < s.knots.size(); ++k) s.knots[k] = 1.0;
  return out;
}

}  // namespace cloudcurves::features_detail
