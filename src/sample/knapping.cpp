#include "knapping.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/random.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "stone_geometry.h"

namespace cloudcurves::sample::detail {
namespace {

// Remaining material must stay above half the blank's thickness on central columns.
struct Column {
  double x, y, top;
};

std::vector<Column> central_columns(const StoneBlank& blank) {
  std::vector<Column> cols;
  const double step = 2.5;
  for (double x = -blank.a; x <= blank.a; x += step)
    for (double y = -1.2 * blank.b; y <= 1.2 * blank.b; y += step) {
      const double X = x / blank.a, den = 1 - blank.taper * X;
      if (den <= 0) continue;
      const double Y = y / blank.b / den;
      if (X * X + Y * Y > 0.55 * 0.55) continue;
      const double top = blank.face_height(x, y);
      if (top > 0) cols.push_back({x, y, top});
    }
  return cols;
}

bool thick_enough(const std::vector<Column>& cols, const std::vector<StoneScar>& scars, const StoneScar& extra) {
  std::vector<std::pair<double, double>> iv;
  for (const Column& c : cols) {
    iv.clear();
    auto add = [&](const StoneScar& s) {
      const double dx = c.x - s.centre.x(), dy = c.y - s.centre.y();
      const double h2 = s.radius * s.radius - dx * dx - dy * dy;
      if (h2 <= 0) return;
      const double h = std::sqrt(h2);
      const double lo = std::max(-c.top, s.centre.z() - h), hi = std::min(c.top, s.centre.z() + h);
      if (hi > lo) iv.emplace_back(lo, hi);
    };
    for (const StoneScar& s : scars) add(s);
    add(extra);
    std::sort(iv.begin(), iv.end());
    double removed = 0, end = -std::numeric_limits<double>::infinity();
    for (const auto& [lo, hi] : iv) {
      if (hi <= end) continue;
      removed += hi - std::max(lo, end);
      end = hi;
    }
    if (2 * c.top - removed < 0.5 * 2 * c.top) return false;
  }
  return true;
}

// A cap of the scar's sphere containing its part inside the blank: 1-degree grid, widened 3 deg.
bool compute_cap(const StoneBlank& blank, StoneScar& s) {
  Vec3d a0 = -s.centre;
  a0 = a0.norm() > 0 ? Vec3d(a0.normalized()) : Vec3d(Vec3d::UnitZ());
  Vec3d e1, e2;
  frame(a0, e1, e2);
  std::vector<Vec3d> dirs;
  for (int i = 0; i <= 180; ++i) {
    const double t = i * kDeg;
    const int nphi = i == 0 || i == 180 ? 1 : 360;
    for (int j = 0; j < nphi; ++j) {
      const double ph = j * kDeg;
      const Vec3d d = std::cos(t) * a0 + std::sin(t) * (std::cos(ph) * e1 + std::sin(ph) * e2);
      if (blank.implicit(s.centre + s.radius * d) < 0) dirs.push_back(d);
    }
  }
  if (dirs.empty()) return false;
  Vec3d mean = Vec3d::Zero();
  for (const Vec3d& d : dirs) mean += d;
  const Vec3d axis = mean.norm() > 1e-6 ? Vec3d(mean.normalized()) : a0;
  double min_cos = 1;
  for (const Vec3d& d : dirs) min_cos = std::min(min_cos, axis.dot(d));
  const double angle = std::min(M_PI, std::acos(std::clamp(min_cos, -1.0, 1.0)) + 3 * kDeg);
  s.cap_axis = axis;
  s.cap_cos = std::cos(angle);
  return true;
}

double cap_area(const StoneScar& s) { return 2 * M_PI * s.radius * s.radius * (1 - s.cap_cos); }

// Monte Carlo area of scar i on the final surface.
double visible_area(const StoneTool& tool, std::size_t i, int samples, std::uint64_t stream) {
  const StoneScar& s = tool.scars[i];
  std::vector<const StoneScar*> near;
  for (std::size_t j = 0; j < tool.scars.size(); ++j)
    if (j != i && (tool.scars[j].centre - s.centre).norm() < tool.scars[j].radius + s.radius) near.push_back(&tool.scars[j]);
  Vec3d e1, e2;
  frame(s.cap_axis, e1, e2);
  Rng rng(tool.seed, stream);
  int hits = 0;
  for (int k = 0; k < samples; ++k) {
    const Vec3d x = cap_point(s, e1, e2, rng.uniform(s.cap_cos, 1.0), 2 * M_PI * rng.uniform());
    bool covered = false;
    for (const StoneScar* other : near)
      if (inside_ball(*other, x)) {
        covered = true;
        break;
      }
    if (!covered && tool.blank.implicit(x) < 0) ++hits;
  }
  return cap_area(s) * hits / samples;
}

}  // namespace

StoneTool knap(const KnappingPlan& plan, std::uint64_t seed, int scars_per_face) {
  if (scars_per_face < 1 || scars_per_face > plan.max_scars_per_face)
    throw Error(std::string(plan.function) + ": scars_per_face=" + std::to_string(scars_per_face) + " is outside 1.." +
                std::to_string(plan.max_scars_per_face));
  StoneTool tool;
  tool.seed = seed;
  StoneBlank& blank = tool.blank;
  blank.a = plan.length / 2;
  blank.taper = plan.taper;
  const double g = profile_max(blank.taper);
  blank.b = plan.width / 2 / g;
  blank.c = plan.thickness / 2 / g;

  // Outline (the blank's equator) by arc length, to space margin scars evenly along it.
  const int table = 4096;
  std::vector<double> arc(table + 1, 0.0);
  auto equator = [&](double phi) { return blank.point(Vec3d(std::cos(phi), std::sin(phi), 0)); };
  for (int k = 1; k <= table; ++k)
    arc[k] = arc[k - 1] + (equator(2 * M_PI * k / table) - equator(2 * M_PI * (k - 1) / table)).norm();
  const double perimeter = arc[table];
  auto phi_at = [&](double length) {
    length = std::fmod(std::fmod(length, perimeter) + perimeter, perimeter);
    const auto it = std::upper_bound(arc.begin(), arc.end(), length);
    const int k = std::clamp(static_cast<int>(it - arc.begin()) - 1, 0, table - 1);
    const double f = (length - arc[k]) / (arc[k + 1] - arc[k]);
    return 2 * M_PI * (k + f) / table;
  };

  const std::vector<Column> cols = central_columns(blank);
  const int n_margin = scars_per_face < 3 ? scars_per_face
                                          : std::max(3, static_cast<int>(std::floor(plan.margin_share * scars_per_face + 0.5)));
  const int n_face = scars_per_face - n_margin;
  Rng rng(seed, 0x5ca5ull);
  for (int face = 1; face >= -1; face -= 2) {
    const double sigma = face;
    for (int k = 0; k < n_margin; ++k) {
      for (int attempt = 0; attempt < 30; ++attempt) {
        const double slot = k + (face < 0 ? 0.5 : 0.0) + rng.uniform(-plan.margin_jitter, plan.margin_jitter);
        const Vec3d m = equator(phi_at(slot * perimeter / n_margin));
        const Vec3d n = blank.normal(m);
        const Vec3d tangent = Vec3d::UnitZ().cross(n).normalized();
        const double radius = rng.uniform(plan.margin_radius.lo, plan.margin_radius.hi);
        const double depth = rng.uniform(plan.margin_depth.lo, plan.margin_depth.hi);
        const double gamma = rng.uniform(plan.margin_elevation_deg.lo, plan.margin_elevation_deg.hi) * kDeg;
        const double tilt = rng.uniform(plan.margin_tilt_deg.lo, plan.margin_tilt_deg.hi) * kDeg;
        const Vec3d nu = std::cos(gamma) * n +
                         sigma * std::sin(gamma) * (std::cos(tilt) * Vec3d::UnitZ() + std::sin(tilt) * tangent);
        StoneScar s;
        s.centre = m + (radius - depth) * nu;
        s.radius = radius;
        s.face = face;
        s.margin = true;
        if (!thick_enough(cols, tool.scars, s)) continue;
        tool.scars.push_back(s);
        break;
      }
    }
    std::vector<Vec3d> impacts;  // of this face's face scars, for plan.face_spacing
    for (int k = 0; k < n_face; ++k) {
      for (int attempt = 0; attempt < 30; ++attempt) {
        const double r = rng.uniform(plan.face_reach.lo, plan.face_reach.hi), alpha = 2 * M_PI * rng.uniform();
        const Vec3d sdir(r * std::cos(alpha), r * std::sin(alpha), sigma * std::sqrt(1 - r * r));
        const Vec3d t = blank.point(sdir);
        const double radius = rng.uniform(plan.face_radius.lo, plan.face_radius.hi);
        const double depth = rng.uniform(plan.face_depth.lo, plan.face_depth.hi);
        StoneScar s;
        s.centre = t + (radius - depth) * blank.normal(t);
        s.radius = radius;
        s.face = face;
        s.margin = false;
        const bool crowded = std::any_of(impacts.begin(), impacts.end(), [&](const Vec3d& q) {
          return (q - t).squaredNorm() < plan.face_spacing * plan.face_spacing;
        });
        if (crowded || !thick_enough(cols, tool.scars, s)) continue;
        tool.scars.push_back(s);
        impacts.push_back(t);
        break;
      }
    }
  }

  // Caps; drop scars that miss the blank.
  std::vector<StoneScar> kept;
  for (StoneScar s : tool.scars)
    if (compute_cap(blank, s)) kept.push_back(s);
  tool.scars = std::move(kept);

  // Drop the least visible scar while any is below the minimum facet area (removing a ball only
  // changes the areas of the scars whose balls meet it).
  const double min_area = plan.min_visible_area;
  std::vector<double> areas(tool.scars.size());
  for (std::size_t i = 0; i < tool.scars.size(); ++i) areas[i] = visible_area(tool, i, 6000, 1000 + i);
  for (std::uint64_t round = 1; !tool.scars.empty(); ++round) {
    const std::size_t worst = static_cast<std::size_t>(std::min_element(areas.begin(), areas.end()) - areas.begin());
    if (areas[worst] >= min_area) break;
    const StoneScar gone = tool.scars[worst];
    tool.scars.erase(tool.scars.begin() + static_cast<std::ptrdiff_t>(worst));
    areas.erase(areas.begin() + static_cast<std::ptrdiff_t>(worst));
    for (std::size_t i = 0; i < tool.scars.size(); ++i)
      if ((tool.scars[i].centre - gone.centre).norm() < tool.scars[i].radius + gone.radius)
        areas[i] = visible_area(tool, i, 6000, 1000 + i + 100000 * round);
  }
  const std::size_t before_repair = tool.scars.size();
  // Close gaps in the edge: while some stretch of the blank's outline lies outside every ball
  // (with repair_each_face: outside every ball of one face), add a margin scar at its middle (on
  // the face lacking one there, else the face with fewer margin scars), at most max_repairs times.
  // These may be small (at the tip): they are dropped only below a quarter of the minimum facet
  // area. covered_from(m, face): is m inside a ball struck from `face` (0: from either)?
  auto covered_from = [&](const Vec3d& m, int face) {
    for (const StoneScar& sc : tool.scars)
      if ((face == 0 || sc.face == face) && inside_ball(sc, m)) return true;
    return false;
  };
  auto covered = [&](const Vec3d& m) {
    return plan.repair_each_face ? covered_from(m, 1) && covered_from(m, -1) : covered_from(m, 0);
  };
  auto uncovered_run = [&](double& mid_length) {
    const int samples = 1440;
    std::vector<char> cov(samples);
    for (int k = 0; k < samples; ++k) cov[k] = covered(equator(phi_at(perimeter * k / samples)));
    int best_len = 0, best_start = 0;
    for (int k = 0; k < samples; ++k) {
      if (cov[k] || !cov[(k + samples - 1) % samples]) continue;  // k starts an uncovered run
      int len = 0;
      while (len < samples && !cov[(k + len) % samples]) ++len;
      if (len > best_len) best_len = len, best_start = k;
    }
    if (best_len == 0 && !cov[0]) best_len = samples;  // nothing covered at all
    mid_length = perimeter * (best_start + 0.5 * best_len) / samples;
    return best_len;
  };
  for (int repair = 0; repair < plan.max_repairs; ++repair) {
    double mid = 0;
    if (uncovered_run(mid) == 0) break;
    int front = 0;
    for (const StoneScar& sc : tool.scars) front += sc.margin ? sc.face : 0;
    int face = front > 0 ? -1 : 1;
    const Vec3d gap = equator(phi_at(mid));
    if (plan.repair_each_face && covered_from(gap, 1) != covered_from(gap, -1)) face = covered_from(gap, 1) ? -1 : 1;
    for (int attempt = 0; attempt < 30; ++attempt) {
      const Vec3d m = gap;
      const Vec3d n = blank.normal(m);
      const double radius = rng.uniform(plan.repair_radius.lo, plan.repair_radius.hi);
      const double depth = rng.uniform(plan.repair_depth.lo, plan.repair_depth.hi);
      const double gamma = rng.uniform(plan.margin_elevation_deg.lo, plan.margin_elevation_deg.hi) * kDeg;
      const Vec3d nu = std::cos(gamma) * n + face * std::sin(gamma) * Vec3d::UnitZ();
      StoneScar s;
      s.centre = m + (radius - depth) * nu;
      s.radius = radius;
      s.face = face;
      s.margin = true;
      if (!thick_enough(cols, tool.scars, s) || !compute_cap(blank, s)) continue;
      tool.scars.push_back(s);
      break;
    }
  }

  const std::size_t before_repair_end = tool.scars.size();
  for (std::size_t i = before_repair_end; i-- > before_repair;)
    if (visible_area(tool, i, 8000, 3000 + i) < 0.25 * min_area)
      tool.scars.erase(tool.scars.begin() + static_cast<std::ptrdiff_t>(i));
  for (std::size_t i = 0; i < tool.scars.size(); ++i) tool.scars[i].visible_area = visible_area(tool, i, 30000, 5000 + i);

  double bound = 0;
  for (int i = 0; i <= 180; ++i)
    for (int j = 0; j < 360; ++j) {
      const double t = i * kDeg, ph = j * kDeg;
      bound = std::max(bound, blank.area_element(Vec3d(std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t))));
    }
  tool.blank_area_bound = 1.1 * bound;
  return tool;
}

}  // namespace cloudcurves::sample::detail
