#include <cloudcurves/features/land_split.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/format.h>

#include "corner_profile.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cloudcurves {

void validate(const LandSplitOptions& o, const char* function) {
  const auto bad = [&](const char* name, double v, const char* range) {
    throw Error(std::string(function) + ": " + name + "=" + format_number(v) + " is outside " + range);
  };
  if (!(o.min_turn_deg > 0 && o.min_turn_deg < 90)) bad("min_turn_deg", o.min_turn_deg, "(0, 90)");
  if (!(o.min_offset_spacings >= 0.5 && o.min_offset_spacings <= 8))
    bad("min_offset_spacings", o.min_offset_spacings, "[0.5, 8]");
  if (!(o.half_width_spacings >= 2 * o.min_offset_spacings && o.half_width_spacings <= 32))
    bad("half_width_spacings", o.half_width_spacings, "[2 x min_offset_spacings, 32]");
  if (!(o.half_length_spacings >= 1 && o.half_length_spacings <= 16))
    bad("half_length_spacings", o.half_length_spacings, "[1, 16]");
  if (!(o.max_misfit_ratio > 0 && o.max_misfit_ratio < 1)) bad("max_misfit_ratio", o.max_misfit_ratio, "(0, 1)");
  if (!(o.max_flat_turn >= 0 && o.max_flat_turn < 1)) bad("max_flat_turn", o.max_flat_turn, "[0, 1)");
  if (!(o.min_fraction > 0 && o.min_fraction <= 1)) bad("min_fraction", o.min_fraction, "(0, 1]");
  if (!(o.max_corner_width_spacings >= 2 * o.min_offset_spacings && o.max_corner_width_spacings <= 2 * o.half_width_spacings))
    bad("max_corner_width_spacings", o.max_corner_width_spacings, "[2 x min_offset_spacings, 2 x half_width_spacings]");
  if (!(o.min_gain_noise2 > 0 && std::isfinite(o.min_gain_noise2))) bad("min_gain_noise2", o.min_gain_noise2, "(0, inf)");
  if (!(o.noise >= 0 && std::isfinite(o.noise))) bad("noise", o.noise, "[0, inf)");
}

namespace {

// A profile across a line: offsets a (across) and heights h (along the normal), in spacings,
// sorted by a, with prefix sums so that every least-squares fit of a broken line over it is
// O(1).
struct Profile {
  std::vector<double> a, h;
  std::vector<double> n, sa, saa, sh, sah;  // prefix sums: [k] sums the first k points
  double shh = 0;

  void finish() {
    const std::size_t m = a.size();
    n.assign(m + 1, 0);
    sa = saa = sh = sah = n;
    for (std::size_t k = 0; k < m; ++k) {
      n[k + 1] = n[k] + 1;
      sa[k + 1] = sa[k] + a[k];
      saa[k + 1] = saa[k] + a[k] * a[k];
      sh[k + 1] = sh[k] + h[k];
      sah[k + 1] = sah[k] + a[k] * h[k];
      shh += h[k] * h[k];
    }
  }
  std::size_t first_at_least(double x) const { return std::lower_bound(a.begin(), a.end(), x) - a.begin(); }
  std::size_t first_above(double x) const { return std::upper_bound(a.begin(), a.end(), x) - a.begin(); }
};

// Sums of one region [lo, hi) for a hinge max(0, a - k) (right) or min(0, a - k) (left): the
// hinge's sum, its products with a and with itself, and with h.
struct Hinge {
  double s = 0, sa = 0, ss = 0, sh = 0;
};
Hinge hinge(const Profile& p, std::size_t lo, std::size_t hi, double k) {
  const double cnt = p.n[hi] - p.n[lo], A = p.sa[hi] - p.sa[lo], AA = p.saa[hi] - p.saa[lo];
  const double H = p.sh[hi] - p.sh[lo], AH = p.sah[hi] - p.sah[lo];
  return {A - k * cnt, AA - k * A, AA - 2 * k * A + k * k * cnt, AH - k * H};
}

struct KinkFit {
  double misfit = std::numeric_limits<double>::infinity();
  double k = 0;
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();
};

// One kink at k: h = b0 + b1 a + b2 max(0, a - k).
KinkFit fit_kink(const Profile& p, double k, std::size_t min_side) {
  KinkFit out;
  const std::size_t m = p.a.size(), at = p.first_above(k);
  if (at < min_side || m - at < min_side) return out;
  const Hinge r = hinge(p, at, m, k);
  Eigen::Matrix3d g;
  g << p.n[m], p.sa[m], r.s, p.sa[m], p.saa[m], r.sa, r.s, r.sa, r.ss;
  const Eigen::Vector3d c(p.sh[m], p.sah[m], r.sh);
  const Eigen::LDLT<Eigen::Matrix3d> solve(g);
  if (solve.info() != Eigen::Success) return out;
  out.beta = solve.solve(c);
  if (!out.beta.allFinite()) return out;
  out.misfit = std::max(0.0, p.shh - out.beta.dot(c));
  out.k = k;
  return out;
}

struct TwoKinkFit {
  double misfit = std::numeric_limits<double>::infinity();
  double left = 0, right = 0;
  Eigen::Vector4d beta = Eigen::Vector4d::Zero();
};

// A flat between kinks at l < r: h = b0 + b1 a + b2 min(0, a - l) + b3 max(0, a - r).
TwoKinkFit fit_two_kinks(const Profile& p, double l, double r, std::size_t min_side) {
  TwoKinkFit out;
  const std::size_t m = p.a.size(), lo = p.first_at_least(l), hi = p.first_above(r);
  if (lo < min_side || m - hi < min_side || hi < lo + min_side) return out;
  const Hinge left = hinge(p, 0, lo, l), right = hinge(p, hi, m, r);
  Eigen::Matrix4d g;
  g << p.n[m], p.sa[m], left.s, right.s,                //
      p.sa[m], p.saa[m], left.sa, right.sa,             //
      left.s, left.sa, left.ss, 0,                      //
      right.s, right.sa, 0, right.ss;
  const Eigen::Vector4d c(p.sh[m], p.sah[m], left.sh, right.sh);
  const Eigen::LDLT<Eigen::Matrix4d> solve(g);
  if (solve.info() != Eigen::Success) return out;
  out.beta = solve.solve(c);
  if (!out.beta.allFinite()) return out;
  out.misfit = std::max(0.0, p.shh - out.beta.dot(c));
  out.left = l;
  out.right = r;
  return out;
}

double degrees_between_slopes(double from, double to) { return (std::atan(to) - std::atan(from)) * 180 / M_PI; }

// The turn of a quadratic fitted to the profile's points strictly between the kinks, over them.
double flat_turn_deg(const Profile& p, double l, double r) {
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t k = 0; k < p.a.size(); ++k) {
    if (!(p.a[k] > l && p.a[k] < r)) continue;
    const Eigen::Vector3d x(1, p.a[k], p.a[k] * p.a[k]);
    g += x * x.transpose();
    c += x * p.h[k];
    ++count;
  }
  if (count < 5) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d q = g.ldlt().solve(c);
  if (!q.allFinite()) return std::numeric_limits<double>::infinity();
  return std::abs(degrees_between_slopes(q[1] + 2 * q[2] * l, q[1] + 2 * q[2] * r));
}

}  // namespace

namespace {

LandFit height_land(const FeatureInput& input, const KdTree& tree, double spacing, std::uint32_t i, int sign,
                    const LandSplitOptions& o, std::vector<Neighbour>& found) {
  LandFit out;
  const Vec3f t = line_direction(input, i), u = across_direction(input, i);
  if (!t.allFinite() || !u.allFinite()) return out;
  const Vec3f normal = input.d1[i].cross(input.d2[i]);  // d2 = n x d1 (cubic_fit), so d1 x d2 = n
  if (!(normal.norm() > 0.5f)) return out;
  const double w = o.half_width_spacings, len = o.half_length_spacings;
  const Vec3f q = input.positions[i];
  tree.radius(q, static_cast<float>(std::hypot(w, len) * spacing), found);
  std::vector<std::pair<double, double>> points;
  points.reserve(found.size());
  for (const Neighbour& f : found) {
    const std::uint32_t j = f.index;
    const Vec3f e = (input.positions[j] - q) / static_cast<float>(spacing);
    if (std::abs(e.dot(t)) > len) continue;
    const double a = e.dot(u);
    if (std::abs(a) > w) continue;
    // The other face of a thin sheet is not part of the profile.
    const Vec3f nj = input.d1[j].cross(input.d2[j]);
    if (!nj.allFinite() || !(nj.dot(normal) > 0)) continue;
    points.emplace_back(a, e.dot(normal));
  }
  constexpr std::size_t min_side = 4;
  if (points.size() < 4 * min_side) return out;
  std::sort(points.begin(), points.end());
  Profile p;
  p.a.reserve(points.size());
  p.h.reserve(points.size());
  for (const auto& [a, h] : points) {
    p.a.push_back(a);
    p.h.push_back(h);
  }
  p.finish();
  // The best single kink and the best pair, on a grid of one spacing, then refined by quarters
  // and by tenths around the best.
  const double g = o.min_offset_spacings;
  KinkFit kink;
  for (double k = -w; k <= w + 1e-9; k += 1) {
    const KinkFit f = fit_kink(p, k, min_side);
    if (f.misfit < kink.misfit) kink = f;
  }
  TwoKinkFit two;
  for (double l = -w; l <= -g + 1e-9; l += 1)
    for (double r = g; r <= w + 1e-9; r += 1) {
      const TwoKinkFit f = fit_two_kinks(p, l, r, min_side);
      if (f.misfit < two.misfit) two = f;
    }
  if (!std::isfinite(two.misfit) || !std::isfinite(kink.misfit)) return out;
  for (const double step : {0.25, 0.1}) {
    const double reach = 3 * step + 1e-9;
    const KinkFit best_kink = kink;
    for (double d = -reach; d <= reach; d += step) {
      const KinkFit f = fit_kink(p, std::clamp(best_kink.k + d, -w, w), min_side);
      if (f.misfit < kink.misfit) kink = f;
    }
    const TwoKinkFit best = two;
    for (double dl = -reach; dl <= reach; dl += step)
      for (double dr = -reach; dr <= reach; dr += step) {
        const double l = std::clamp(best.left + dl, -w, -g), r = std::clamp(best.right + dr, g, w);
        const TwoKinkFit f = fit_two_kinks(p, l, r, min_side);
        if (f.misfit < two.misfit) two = f;
      }
  }
  // Tests: the pair explains most of what one kink leaves, both kinks turn the line's way by at
  // least min_turn, and the flat between them is flat.
  if (!(two.misfit <= o.max_misfit_ratio * kink.misfit)) return out;
  const Eigen::Vector4d& b = two.beta;
  const double left_turn = degrees_between_slopes(b[1] + b[2], b[1]);  // left flank -> flat
  const double right_turn = degrees_between_slopes(b[1], b[1] + b[3]);  // flat -> right flank
  // A ridge turns down at both kinks: its slope falls from left to right.
  const double lt = -sign * left_turn, rt = -sign * right_turn;
  if (!(lt >= o.min_turn_deg && rt >= o.min_turn_deg)) return out;
  if (!(flat_turn_deg(p, two.left, two.right) <= o.max_flat_turn * std::min(lt, rt))) return out;
  const Vec3d qd = q.cast<double>(), ud = u.cast<double>(), nd = normal.normalized().cast<double>();
  out.land = true;
  out.left = qd + spacing * (two.left * ud + (b[0] + b[1] * two.left) * nd);
  out.right = qd + spacing * (two.right * ud + (b[0] + b[1] * two.right) * nd);
  out.left_turn_deg = lt;
  out.right_turn_deg = rt;
  return out;
}

constexpr double kCleanNoiseSpacings = 0.25;  // below this noise (in spacings) a scan is clean
constexpr std::size_t kMaxCornerPoints = 256;
constexpr double kMaxLengthFactor = 2;  // the profile's length under noise: at most twice the clean one

// The same land from the profile fitted by orthogonal distances (corner_profile.h), over the
// points as scanned where they were denoised: the denoising disc spans a land a few spacings
// wide and rounds it, the scan keeps its corners under the noise.
LandFit corner_land(const FeatureInput& input, const KdTree& tree, double spacing, std::uint32_t i, int sign,
                    const LandSplitOptions& o, std::vector<Neighbour>& found) {
  LandFit out;
  const Vec3f t = line_direction(input, i), u = across_direction(input, i);
  if (!t.allFinite() || !u.allFinite()) return out;
  const Vec3f normal = input.d1[i].cross(input.d2[i]);
  if (!(normal.norm() > 0.5f)) return out;
  // Under noise more of the line: the half-length times twice the noise in spacings, where that
  // is over one (at most twice), so that the corners rest on more points as the noise spreads them.
  const double noise = o.noise / spacing, w = o.half_width_spacings;
  const double len = o.half_length_spacings * std::clamp(2 * noise, 1.0, kMaxLengthFactor);
  const Vec3f q = input.positions[i];
  const Vec3f* scan = input.scanned ? input.scanned : input.positions;
  tree.radius_unordered(q, static_cast<float>((std::hypot(w, w, len) + 3 * noise) * spacing), found);
  std::vector<Eigen::Vector2d> points;
  points.reserve(found.size());
  for (const Neighbour& f : found) {
    const std::uint32_t j = f.index;
    const Vec3f e = (scan[j] - q) / static_cast<float>(spacing);
    if (std::abs(e.dot(t)) > len) continue;
    const double a = e.dot(u), h = sign * e.dot(normal);
    if (std::abs(a) > w || std::abs(h) > w) continue;
    // The far face of a thin sheet is left out; a flank square to the point's face is not.
    const Vec3f nj = input.d1[j].cross(input.d2[j]);
    if (!nj.allFinite() || !(nj.dot(normal) > -0.5f * normal.norm() * nj.norm())) continue;
    points.emplace_back(a, h);
  }
  // Only where the profile falls steeply somewhere (a twentieth of its points more than 45
  // degrees below the line point): where it does not, the height profile has seen it as well
  // (a stone tool's shallow aretes never pay for the fit).
  const auto steep = std::count_if(points.begin(), points.end(), [](const Eigen::Vector2d& p) { return -p.y() > std::abs(p.x()); });
  if (20 * steep < static_cast<std::ptrdiff_t>(points.size())) return out;
  // At most kMaxCornerPoints, every k-th (the fit's cost grows with them, its precision hardly
  // past a few hundred).
  if (points.size() > kMaxCornerPoints) {
    const std::size_t stride = (points.size() + kMaxCornerPoints - 1) / kMaxCornerPoints;
    std::size_t kept = 0;
    for (std::size_t k = 0; k < points.size(); k += stride) points[kept++] = points[k];
    points.resize(kept);
  }
  const double clip = std::max(1.5, 3 * noise);
  const features_detail::CornerFit f = features_detail::fit_corners(points, w, clip);
  if (!f.found) return out;
  const double g = o.min_offset_spacings;
  // Two corners apart, the line point between them or on one (the line may run on either
  // crease, or between), both inside the window.
  const double width = (f.right - f.left).norm();  // along the flat, not across the line's frame
  if (!(width >= 2 * g && width <= o.max_corner_width_spacings && f.left.x() <= g && f.right.x() >= -g &&
        f.left.x() >= -w && f.right.x() <= w))
    return out;
  if (!(f.left_turn_deg >= o.min_turn_deg && f.right_turn_deg >= o.min_turn_deg)) return out;
  // The noise the misfits are read against: the scan's, but at least the quarter spacing under
  // which the pipeline calls a scan clean (the estimates' tilt of the profile adds that much).
  const double floor2 = std::max(noise, kCleanNoiseSpacings) * std::max(noise, kCleanNoiseSpacings);
  const bool explained = f.two_misfit <= o.max_misfit_ratio * f.one_misfit ||
                         f.one_misfit - f.two_misfit >= o.min_gain_noise2 * floor2;
  if (!explained) return out;
  // Not a fillet: the corners fit better than a round between the same flanks, by the same test.
  const double round = features_detail::round_misfit(points, f, w, clip);
  const bool cornered = f.two_misfit <= o.max_misfit_ratio * round || round - f.two_misfit >= o.min_gain_noise2 * floor2;
  if (!cornered) return out;
  const Vec3d qd = q.cast<double>(), ud = u.cast<double>(), nd = (sign * normal.normalized()).cast<double>();
  out.land = true;
  out.left = qd + spacing * (f.left.x() * ud + f.left.y() * nd);
  out.right = qd + spacing * (f.right.x() * ud + f.right.y() * nd);
  out.left_turn_deg = f.left_turn_deg;
  out.right_turn_deg = f.right_turn_deg;
  return out;
}

}  // namespace

LandFit fit_land(const FeatureInput& input, const KdTree& tree, double spacing, std::uint32_t i, int sign,
                 const LandSplitOptions& o, std::vector<Neighbour>& found) {
  const LandFit height = height_land(input, tree, spacing, i, sign, o, found);
  if (height.land) return height;
  return corner_land(input, tree, spacing, i, sign, o, found);
}

std::vector<LandLines> split_lands(const FeatureInput& input, const KdTree& tree, double spacing, int sign,
                                   const std::vector<std::vector<std::uint32_t>>& lines,
                                   const LandSplitOptions& o) {
  validate(input, "split_lands");
  validate(o, "split_lands");
  if (tree.size() != input.size) throw Error("split_lands: the tree is over another cloud");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw Error("split_lands: spacing must be positive and finite");
  if (sign != 1 && sign != -1) throw Error("split_lands: sign must be +1 (ridges) or -1 (valleys)");
  std::vector<std::uint32_t> all;
  std::vector<std::size_t> first(lines.size() + 1, 0);
  for (std::size_t l = 0; l < lines.size(); ++l) {
    for (std::uint32_t i : lines[l]) {
      if (i >= input.size) throw Error("split_lands: point index " + std::to_string(i) + " outside the cloud");
      all.push_back(i);
    }
    first[l + 1] = all.size();
  }
  // First up to 16 points spread along each line; the rest of a line only where at least half
  // the needed share of those is on a flat (most lines are single creases).
  std::vector<LandFit> fits(all.size());
  const auto fit_all = [&](const std::vector<std::size_t>& which) {
#pragma omp parallel if (which.size() > 256)
    {
      std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 64)
      for (std::int64_t w = 0; w < static_cast<std::int64_t>(which.size()); ++w)
        fits[which[w]] = fit_land(input, tree, spacing, all[which[w]], sign, o, found);
    }
  };
  constexpr std::size_t kScreen = 16;
  std::vector<std::size_t> screen, rest;
  std::vector<std::uint8_t> screened(all.size(), 0);
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const std::size_t count = first[l + 1] - first[l], step = (count + kScreen - 1) / kScreen;
    for (std::size_t k = 0; k < count; k += std::max<std::size_t>(step, 1)) {
      screen.push_back(first[l] + k);
      screened[first[l] + k] = 1;
    }
  }
  fit_all(screen);
  for (std::size_t l = 0; l < lines.size(); ++l) {
    std::size_t tried = 0, lands = 0;
    for (std::size_t k = first[l]; k < first[l + 1]; ++k)
      if (screened[k]) {
        ++tried;
        lands += fits[k].land;
      }
    if (static_cast<double>(lands) < 0.5 * o.min_fraction * static_cast<double>(tried)) continue;
    for (std::size_t k = first[l]; k < first[l + 1]; ++k)
      if (!screened[k]) rest.push_back(k);
  }
  fit_all(rest);
  std::vector<LandLines> out(lines.size());
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const std::size_t begin = first[l], end = first[l + 1], count = end - begin;
    std::size_t lands = 0;
    for (std::size_t k = begin; k < end; ++k) lands += fits[k].land;
    if (count < 2 || static_cast<double>(lands) < o.min_fraction * static_cast<double>(count)) continue;
    // Each point's two kinks, in the order that continues the previous point's (the across
    // direction's sign is arbitrary); a point without a fit takes the offsets of the nearest
    // point along the line that has one.
    std::vector<std::size_t> source(count);
    std::size_t last = count;
    for (std::size_t k = 0; k < count; ++k) {
      if (fits[begin + k].land) last = k;
      source[k] = last;
    }
    last = count;
    for (std::size_t k = count; k-- > 0;) {
      if (fits[begin + k].land) last = k;
      if (source[k] == count || (last != count && last - k < k - source[k])) source[k] = last;
    }
    LandLines& split = out[l];
    std::vector<float> left_turns, right_turns;
    for (std::size_t k = 0; k < count; ++k) {
      const LandFit& f = fits[begin + source[k]];
      const Vec3d shift = input.positions[all[begin + k]].cast<double>() - input.positions[all[begin + source[k]]].cast<double>();
      Vec3d a = f.left + shift, b = f.right + shift;
      double ta = f.left_turn_deg, tb = f.right_turn_deg;
      if (k > 0 && (a - split.left.back()).norm() + (b - split.right.back()).norm() >
                       (a - split.right.back()).norm() + (b - split.left.back()).norm()) {
        std::swap(a, b);
        std::swap(ta, tb);
      }
      split.left.push_back(a);
      split.right.push_back(b);
      if (source[k] == k) {
        left_turns.push_back(static_cast<float>(ta));
        right_turns.push_back(static_cast<float>(tb));
      }
    }
    split.left_turn_deg = upper_median(left_turns);
    split.right_turn_deg = upper_median(right_turns);
  }
  return out;
}

}  // namespace cloudcurves
