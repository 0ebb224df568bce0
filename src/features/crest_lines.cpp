#include <cloudcurves/features/crest_lines.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/index/kdtree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "side_plane.h"

namespace cloudcurves {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

// The points of one type as a cloud of their own, with its tree, so that every query meets
// candidates only.
struct Subset {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  std::vector<std::uint32_t> index;  // subset -> cloud index
};

Subset make_subset(const FeatureInput& input, const std::vector<std::uint32_t>& points, const char* function) {
  Subset s;
  s.index = points;
  s.cloud.points.reserve(points.size());
  for (std::uint32_t i : points) {
    if (i >= input.size)
      throw Error(std::string(function) + ": point index " + std::to_string(i) + " outside the cloud (" +
                  std::to_string(input.size) + " points)");
    s.cloud.points.push_back(input.positions[i]);
  }
  if (!points.empty()) s.tree = std::make_unique<KdTree>(s.cloud);
  return s;
}


}  // namespace

void validate(const CrestOptions& o, const char* function) {
  const std::string f = function;
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw Error(f + ": " + name + "=" + std::to_string(v) + " must be positive");
  };
  positive(o.slice, "slice");
  positive(o.suppress_radius, "suppress_radius");
  positive(o.max_link, "max_link");
  if (!(o.max_off_surface >= 0) || !std::isfinite(o.max_off_surface))
    throw Error(f + ": max_off_surface=" + format_number(o.max_off_surface) + " must be >= 0 (0: not tested)");
  if (!(o.max_angle_deg > 0 && o.max_angle_deg <= 90))
    throw Error(f + ": max_angle_deg=" + format_number(o.max_angle_deg) + " must be in (0, 90]");
}

std::vector<std::uint32_t> crest_points(const FeatureInput& input, const std::vector<float>& strength,
                                        const std::vector<std::uint32_t>& points, const CrestOptions& o) {
  validate(input, "crest_points");
  validate(o, "crest_points");
  if (strength.size() != input.size) throw Error("crest_points: one strength per point is needed");
  const Subset s = make_subset(input, points, "crest_points");
  const std::size_t n = points.size();
  std::vector<std::uint8_t> keep(n, 0);
  // Across: within a quarter slice (half a spacing) along the line, or, farther out, more across
  // than along; the points ahead and behind are the line's own and must not compete.
  const float quarter = static_cast<float>(0.25 * o.slice);
#pragma omp parallel
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 512)
    for (std::int64_t a = 0; a < static_cast<std::int64_t>(n); ++a) {
      const std::uint32_t i = points[a];
      const Vec3f& t = line_direction(input, i);
      const float own = std::abs(strength[i]);
      s.tree->radius(input.positions[i], static_cast<float>(o.suppress_radius), found);
      bool best = true;
      for (const Neighbour& f : found) {
        const std::uint32_t j = s.index[f.index];
        if (j == i) continue;
        const Vec3f e = input.positions[j] - input.positions[i];
        if (t.allFinite()) {
          const float along = std::abs(e.dot(t));
          if (along > quarter && along > 0.3f * std::sqrt(f.dist2)) continue;  // ahead or behind
        }
        const float other = std::abs(strength[j]);
        if (other > own || (other == own && j < i)) {
          best = false;
          break;
        }
      }
      keep[a] = best;
    }
  }
  std::vector<std::uint32_t> out;
  for (std::size_t a = 0; a < n; ++a)
    if (keep[a]) out.push_back(points[a]);
  return out;
}

FeatureGraph link_crest_points(const FeatureInput& input, const std::vector<std::uint32_t>& crests,
                               const CrestOptions& o) {
  validate(input, "link_crest_points");
  validate(o, "link_crest_points");
  FeatureGraph out;
  const Subset s = make_subset(input, crests, "link_crest_points");
  const std::size_t n = crests.size();
  if (n == 0) return out;
  const float cos_max = static_cast<float>(std::cos(o.max_angle_deg * M_PI / 180));
  std::vector<std::uint32_t> ahead(n, kNone), behind(n, kNone);
#pragma omp parallel
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 512)
    for (std::int64_t a = 0; a < static_cast<std::int64_t>(n); ++a) {
      const std::uint32_t i = crests[a];
      const Vec3f t = line_direction(input, i);
      if (!t.allFinite()) continue;
      const double reach = std::min(o.max_link, static_cast<double>(input.reach[i]) + o.slice);
      s.tree->radius(input.positions[i], static_cast<float>(reach), found);  // nearest first
      for (const Neighbour& f : found) {
        const std::uint32_t j = s.index[f.index];
        if (j == i) continue;
        const Vec3f e = input.positions[j] - input.positions[i];
        const float along = e.dot(t);
        const float lateral = (e - along * t).norm();
        if (lateral > std::abs(along)) continue;  // outside the cone around the line
        const Vec3f tj = line_direction(input, j);
        if (!tj.allFinite() || std::abs(tj.dot(t)) < cos_max) continue;
        std::uint32_t& slot = along > 0 ? ahead[a] : behind[a];
        if (slot == kNone) slot = j;
        if (ahead[a] != kNone && behind[a] != kNone) break;
      }
    }
  }
  for (std::size_t a = 0; a < n; ++a) {
    const std::uint32_t i = crests[a];
    for (std::uint32_t j : {ahead[a], behind[a]})
      if (j != kNone) out.edges.push_back({std::min(i, j), std::max(i, j)});
  }
  normalise(out);
  return out;
}

namespace {

// How far the line through x along `dir` passes from the cloud: the least distance across it of
// the points of `found` within `along` of x along it. A crease where two faces meet is a line of
// the surface, so samples straddle it; where the faces' planes meet off the surface (beyond a
// chamfer or a fillet narrower than the side windows' gap), every sample is farther.
double off_surface(const FeatureInput& input, const std::vector<Neighbour>& found, const Vec3d& x, const Vec3d& dir,
                   double along) {
  double nearest = INFINITY;
  for (const Neighbour& f : found) {
    const Vec3d e = input.positions[f.index].cast<double>() - x;
    const double a = e.dot(dir);
    if (std::abs(a) <= along) nearest = std::min(nearest, (e - a * dir).squaredNorm());
  }
  return std::sqrt(nearest);
}

// The planes of place_on_crease on either side of the line through q (direction t, across u):
// beyond 1.5 spacings, within 2 x suppress_radius across and 2 slices along; from the points
// whose normals lie within 90 degrees of `sheet`, unless a side then has too few.
struct SidePlanes {
  LocalPlane a, b;
  Vec3d mean_normal_a, mean_normal_b;
};

bool fit_side_planes(const FeatureInput& input, const KdTree& tree, const Vec3d& q, const Vec3d& t, const Vec3d& u,
                     const Vec3d& sheet, const CrestOptions& o, double spacing, std::vector<Neighbour>& found,
                     SidePlanes& out) {
  tree.radius(q.cast<float>(), static_cast<float>(2 * o.suppress_radius), found);
  features_detail::SideWindow window = features_detail::crease_window(q, t, u, spacing, o);
  window.sheet = sheet;
  auto both = [&] {
    return features_detail::side_plane(input, found, window, 1, out.a, &out.mean_normal_a) &&
           features_detail::side_plane(input, found, window, -1, out.b, &out.mean_normal_b);
  };
  if (both()) return true;
  window.sheet = Vec3d::Zero();
  return both();
}

// The angle in degrees between the two planes, their normals turned to `normal` first, so that
// a fold of 120 degrees reads 120, not 60.
float turn_between(const SidePlanes& s, const Vec3d& normal) {
  const Vec3d &na = s.a.fit.normal, &nb = s.b.fit.normal;
  const Vec3d a_out = na.dot(normal) < 0 ? Vec3d(-na) : na, b_out = nb.dot(normal) < 0 ? Vec3d(-nb) : nb;
  return static_cast<float>(std::acos(std::clamp(a_out.dot(b_out), -1.0, 1.0)) * 180 / M_PI);
}

}  // namespace

std::vector<Vec3d> place_on_crease(const FeatureInput& input, const KdTree& tree, double spacing,
                                   const std::vector<float>& strength, const std::vector<std::uint32_t>& points,
                                   double sigma, const std::vector<std::uint32_t>& line_points, const CrestOptions& o,
                                   std::vector<float>* turn_deg, std::vector<std::uint8_t>* off_crease) {
  validate(input, "place_on_crease");
  validate(o, "place_on_crease");
  if (tree.size() != input.size) throw Error("place_on_crease: the tree is over another cloud");
  if (!(spacing > 0) || !std::isfinite(spacing)) throw Error("place_on_crease: spacing must be positive");
  const Subset s = make_subset(input, points, "place_on_crease");
  std::vector<Vec3d> out(line_points.size());
  if (turn_deg) turn_deg->assign(line_points.size(), NAN);
  if (off_crease) off_crease->assign(line_points.size(), 0);
  const float half = static_cast<float>(0.5 * o.slice);
  const double min_dihedral_cos = std::cos(10 * M_PI / 180);
  const double max_move = 3 * spacing;
#pragma omp parallel if (line_points.size() > 256)
  {
  std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 64)
  for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(line_points.size()); ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const std::uint32_t i = line_points[k];
    out[k] = input.positions[i].cast<double>();
    if (points.empty() || !std::binary_search(points.begin(), points.end(), i)) continue;
    const Vec3f t = line_direction(input, i), u = across_direction(input, i);
    if (!t.allFinite() || !u.allFinite()) continue;
    // First the middle of the band: the strength-weighted mean offset across the line.
    s.tree->radius(input.positions[i], static_cast<float>(o.suppress_radius), found);
    double sum = 0, weight = 0;
    for (const Neighbour& f : found) {
      const std::uint32_t j = s.index[f.index];
      const Vec3f e = input.positions[j] - input.positions[i];
      if (std::abs(e.dot(t)) > half) continue;
      const double w = std::abs(strength[j]) - sigma;
      if (!(w > 0)) continue;
      sum += w * e.dot(u);
      weight += w;
    }
    if (weight > 0) out[k] += (sum / weight) * u.cast<double>();
    // Then, where two faces meet at an angle, onto the line where the planes fitted to either
    // side (leaving out the rounded band in between) intersect: the crease itself, between the
    // samples. Twice, as the first split may have been off the crease.
    const Vec3d td = t.cast<double>(), ud = u.cast<double>();
    const Vec3d n = td.cross(ud).normalized();  // the point's own normal (either sign), for both tests below
    // Its oriented normal: only points whose normals lie within 90 degrees of it are fitted, so
    // that the windows keep to the point's own sheet. Either face of a crease that turns by less
    // than 180 degrees passes; the other face of a thin wall, a few spacings behind, faces away.
    const Vec3d sheet = input.d1[i].cross(input.d2[i]).cast<double>();
    Vec3d q = out[k];
    for (int round = 0; round < 2; ++round) {
      SidePlanes sides;
      if (!fit_side_planes(input, tree, q, td, ud, sheet, o, spacing, found, sides)) break;
      const LocalPlane &a = sides.a, &b = sides.b;
      const Vec3d &ma = sides.mean_normal_a, &mb = sides.mean_normal_b;
      const Vec3d &ca = a.centroid, &na = a.fit.normal, &cb = b.centroid, &nb = b.fit.normal;
      const double c = na.dot(nb);
      if (turn_deg) (*turn_deg)[k] = turn_between(sides, n);
      if (std::abs(c) > min_dihedral_cos) {  // no crease here: a rounded ridge stays as it is
        // Off the crease where both windows hold one face (their points' normals agree) and the
        // two planes are one (less than a spacing apart at q, where a step would part them): a
        // point out on a face, a shallow facet edge. Failing that, where the point's own normal
        // lies in both planes too; where it does not, the windows straddle a thin sheet's two
        // faces and read as one plane beside its rim.
        const auto one_plane = [&] {
          if (!(ma.dot(mb) > 0.25)) return false;
          const Vec3d oa = na.dot(ma) < 0 ? Vec3d(-na) : na, ob = nb.dot(mb) < 0 ? Vec3d(-nb) : nb;
          return std::abs(oa.dot(q - ca) - ob.dot(q - cb)) < spacing;
        };
        if (off_crease && round == 0 &&
            (one_plane() || (std::abs(n.dot(na)) > min_dihedral_cos && std::abs(n.dot(nb)) > min_dihedral_cos)))
          (*off_crease)[k] = 1;
        break;
      }
      // The point of both planes nearest to q: q - [na nb] G^-1 r with G the Gram matrix.
      const double ra = na.dot(q - ca), rb = nb.dot(q - cb);
      const double det = 1 - c * c;
      const double la = (ra - c * rb) / det, lb = (rb - c * ra) / det;
      const Vec3d x = q - la * na - lb * nb;
      if (!x.allFinite() || (x - out[k]).norm() > max_move) {
        if (off_crease && round == 0 && x.allFinite()) (*off_crease)[k] = 1;
        break;
      }
      if (o.max_off_surface > 0 && off_surface(input, found, x, na.cross(nb).normalized(), 2 * o.slice) > o.max_off_surface)
        break;  // the planes meet outside the solid or inside it: a chamfer's corner, not a crease
      q = x;
    }
    out[k] = q;
  }
  }
  return out;
}

std::vector<float> turn_across(const FeatureInput& input, const KdTree& tree, double spacing,
                               const std::vector<std::uint32_t>& at, const CrestOptions& o) {
  validate(input, "turn_across");
  validate(o, "turn_across");
  features_detail::validate_line_points(input, tree, spacing, at, "turn_across");
  std::vector<float> out(at.size(), NAN);
#pragma omp parallel if (at.size() > 256)
  {
    std::vector<Neighbour> found;
#pragma omp for schedule(dynamic, 64)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(at.size()); ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t i = at[k];
      const Vec3f t = line_direction(input, i), u = across_direction(input, i);
      if (!t.allFinite() || !u.allFinite()) continue;
      const Vec3d td = t.cast<double>(), ud = u.cast<double>();
      const Vec3d sheet = input.d1[i].cross(input.d2[i]).cast<double>();
      SidePlanes sides;
      if (fit_side_planes(input, tree, input.positions[i].cast<double>(), td, ud, sheet, o, spacing, found, sides))
        out[k] = turn_between(sides, td.cross(ud).normalized());
    }
  }
  return out;
}

}  // namespace cloudcurves
