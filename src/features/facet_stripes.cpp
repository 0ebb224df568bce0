#include <cloudcurves/features/facet_stripes.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/normals.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "side_plane.h"

namespace cloudcurves {

void validate(const FacetStripeOptions& o, const char* function) {
  const auto bad = [&](const char* name, double v, const char* range) {
    throw Error(std::string(function) + ": " + name + "=" + format_number(v) + " is outside " + range);
  };
  if (!(o.reach_spacings >= 4 && o.reach_spacings <= 256)) bad("reach_spacings", o.reach_spacings, "[4, 256]");
  if (!(o.max_turn_deg >= 0 && o.max_turn_deg <= 90)) bad("max_turn_deg", o.max_turn_deg, "[0, 90]");
  if (!(o.parallel_deg >= 0 && o.parallel_deg <= 90)) bad("parallel_deg", o.parallel_deg, "[0, 90]");
  if (!(o.min_fraction > 0 && o.min_fraction <= 1)) bad("min_fraction", o.min_fraction, "(0, 1]");
}

std::vector<bool> facet_stripes(const FeatureInput& input, const KdTree& tree, double spacing,
                                const std::vector<std::vector<std::uint32_t>>& lines, const FacetStripeOptions& o) {
  validate(input, "facet_stripes");
  validate(o, "facet_stripes");
  if (tree.size() != input.size) throw Error("facet_stripes: the tree is over another cloud");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw Error("facet_stripes: spacing must be positive and finite");
  std::vector<bool> out(lines.size(), false);
  if (o.max_turn_deg <= 0) return out;
  // All line points as one cloud, each with its line's number.
  Cloud line_cloud;
  std::vector<std::uint32_t> point_of, line_of;
  std::vector<std::size_t> first(lines.size() + 1, 0);  // line l's points: [first[l], first[l + 1])
  for (std::size_t l = 0; l < lines.size(); ++l, first[l] = point_of.size())
    for (std::uint32_t i : lines[l]) {
      if (i >= input.size) throw Error("facet_stripes: point index " + std::to_string(i) + " outside the cloud");
      line_cloud.points.push_back(input.positions[i]);
      point_of.push_back(i);
      line_of.push_back(static_cast<std::uint32_t>(l));
    }
  if (lines.size() < 3 || line_cloud.points.empty()) return out;  // a stripe needs a line on either side
  const KdTree line_tree(line_cloud);
  const double reach = o.reach_spacings * spacing, near_along = 3 * spacing, min_across = 2 * spacing;
  const double parallel_cos = std::cos(o.parallel_deg * M_PI / 180), turn_cos = std::cos(o.max_turn_deg * M_PI / 180);
  const double gap = 1.5 * spacing, max_width = 12 * spacing, along = 4 * spacing;
  const double rise = std::tan(o.max_turn_deg * M_PI / 180);
  // Per line point: the line of the nearest parallel neighbour on each side (kNone: none), and
  // whether the surface turns across it by less than max_turn.
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::vector<std::array<std::uint32_t, 2>> beside(point_of.size(), {kNone, kNone});
  std::vector<std::uint8_t> low_turn(point_of.size(), 0);
#pragma omp parallel if (point_of.size() > 256)
  {
    std::vector<Neighbour> found, cloud_found;
#pragma omp for schedule(dynamic, 64)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(point_of.size()); ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t i = point_of[k];
      const Vec3d t = line_direction(input, i).cast<double>(), u = across_direction(input, i).cast<double>();
      if (!t.allFinite() || !u.allFinite()) continue;
      const Vec3d n = t.cross(u);
      const Vec3d p = input.positions[i].cast<double>();
      // The nearest parallel line point of another line on each side, on this sheet.
      line_tree.radius(input.positions[i], static_cast<float>(reach), found);
      double nearest[2] = {0, 0};
      for (const Neighbour& f : found) {
        if (line_of[f.index] == line_of[k]) continue;
        const std::uint32_t j = point_of[f.index];
        const Vec3d e = input.positions[j].cast<double>() - p;
        const double across = e.dot(u);
        if (std::abs(e.dot(t)) > near_along || std::abs(across) < min_across) continue;
        if (std::abs(e.dot(n)) > 0.5 * std::abs(across)) continue;  // another sheet, not a neighbour across
        const Vec3f tj = line_direction(input, j);
        if (!tj.allFinite() || std::abs(tj.cast<double>().dot(t)) < parallel_cos) continue;
        const int side = across > 0 ? 0 : 1;
        if (nearest[side] == 0 || std::abs(across) < nearest[side]) {
          nearest[side] = std::abs(across);
          beside[k][side] = line_of[f.index];
        }
      }
      if (nearest[0] == 0 && nearest[1] == 0) continue;
      // The turn across the line: planes on either side, up to halfway to the neighbours.
      double width = max_width;
      for (double d : nearest)
        if (d > 0) width = std::min(width, 0.5 * d);
      if (width <= gap + spacing) continue;
      tree.radius(input.positions[i], static_cast<float>(std::hypot(width, along)), cloud_found);
      features_detail::SideWindow window;
      window.q = p;
      window.t = t;
      window.u = u;
      window.gap = gap;
      window.width = width;
      window.along = along;
      window.n = n;  // this sheet only: a facet's neighbour rises by at most tan(max_turn) x offset
      window.max_rise = rise;
      window.slack = spacing;
      LocalPlane a, b;
      if (!features_detail::side_plane(input, cloud_found, window, 1, a) ||
          !features_detail::side_plane(input, cloud_found, window, -1, b))
        continue;
      low_turn[k] = std::abs(a.fit.normal.dot(b.fit.normal)) > turn_cos;
    }
  }
  // A line is a facet edge when most of its points turn little and have a parallel line on
  // both sides; then also one with a facet edge beside it on one side (the other side's
  // neighbour may not have been drawn), until no more join. Serial and in line order, so the
  // result does not depend on the threads.
  const auto votes = [&](std::size_t l, bool one_side) {
    std::size_t yes = 0;
    for (std::size_t k = first[l]; k < first[l + 1]; ++k) {
      if (!low_turn[k]) continue;
      const auto& b = beside[k];
      if (one_side ? ((b[0] != kNone && out[b[0]]) || (b[1] != kNone && out[b[1]])) : (b[0] != kNone && b[1] != kNone))
        ++yes;
    }
    return static_cast<double>(yes) >= o.min_fraction * static_cast<double>(lines[l].size());
  };
  for (std::size_t l = 0; l < lines.size(); ++l) out[l] = !lines[l].empty() && votes(l, false);
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t l = 0; l < lines.size(); ++l)
      if (!out[l] && !lines[l].empty() && votes(l, true)) out[l] = grew = true;
  }
  return out;
}

}  // namespace cloudcurves
