// method.md B.5-B.8 in order: feature points, growing, cleaning (thin + prune), closing, then lines
// assembled from branches (with the junction rule), classified sharp or not, and smoothed.
#include <cloudcurves/features/feature_lines.h>

#include <cloudcurves/features/facet_stripes.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/features/line_closing.h>
#include <cloudcurves/spline/fit.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>

#include "duplicate_lines.h"
#include "end_trim.h"
#include "line_smoothing.h"
#include "open_border.h"

namespace cloudcurves {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The unit direction in which a branch leaves its point `at_start ? first : last`, from the
// points within `reach` of it along the branch.
Vec3d leaving_direction(const GraphBranch& b, bool at_start, const std::vector<Vec3f>& positions, double reach) {
  const std::size_t n = b.points.size();
  auto point = [&](std::size_t k) { return positions[b.points[at_start ? k : n - 1 - k]].cast<double>(); };
  const Vec3d origin = point(0);
  Vec3d far = point(1);
  for (std::size_t k = 1; k < n; ++k) {
    far = point(k);
    if ((far - origin).norm() >= reach) break;
  }
  const Vec3d d = far - origin;
  return d.norm() > 0 ? Vec3d(d.normalized()) : Vec3d::Zero();
}

// One output line: branches chained through junctions where they continue each other.
struct Chain {
  std::vector<std::uint32_t> points;
  bool closed = false;
  int junction_ends = 0;
};

// Removes the chains for which `gone(index)` holds, keeping the others' order; returns how many went.
template <class Gone>
std::size_t remove_chains(std::vector<Chain>& chains, Gone gone) {
  std::size_t kept = 0;
  for (std::size_t c = 0; c < chains.size(); ++c) {
    if (gone(c)) continue;
    if (kept != c) chains[kept] = std::move(chains[c]);
    ++kept;
  }
  const std::size_t removed = chains.size() - kept;
  chains.resize(kept);
  return removed;
}

std::vector<Chain> assemble(const FeatureGraph& graph, const std::vector<Vec3f>& positions, const FeatureLineOptions& o,
                            double slice, FeatureLineReport& report) {
  const std::vector<GraphBranch> all = branches(graph);
  const std::vector<std::uint32_t> degree = degrees(graph);
  // Branch ends at each junction.
  struct End {
    std::size_t branch;
    bool at_start;
  };
  std::map<std::uint32_t, std::vector<End>> at_junction;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i].closed) continue;
    if (all[i].end_degree[0] >= 3) at_junction[all[i].points.front()].push_back({i, true});
    if (all[i].end_degree[1] >= 3) at_junction[all[i].points.back()].push_back({i, false});
  }
  report.junctions += at_junction.size();
  // partner[(branch, end)] = the (branch, end) it continues through the junction.
  std::map<std::pair<std::size_t, bool>, std::pair<std::size_t, bool>> partner;
  if (o.junctions == JunctionRule::continue_) {
    const double cos_limit = -std::cos(o.junction_angle_deg * M_PI / 180);
    for (const auto& [vertex, ends] : at_junction) {
      // Pair the most nearly opposite leaving directions first, while straight enough (a crossing
      // of two lines gives two pairs; a T one; a Y with three equal angles none).
      std::vector<Vec3d> leaving;
      for (const End& e : ends) leaving.push_back(leaving_direction(all[e.branch], e.at_start, positions, 4 * slice));
      std::vector<bool> paired(ends.size(), false);
      while (true) {
        double best = cos_limit;
        int bi = -1, bj = -1;
        for (std::size_t i = 0; i < ends.size(); ++i)
          for (std::size_t j = i + 1; j < ends.size(); ++j) {
            if (paired[i] || paired[j] || ends[i].branch == ends[j].branch) continue;  // loops stay
            const double c = leaving[i].dot(leaving[j]);
            if (c < best) {
              best = c;
              bi = static_cast<int>(i);
              bj = static_cast<int>(j);
            }
          }
        if (bi < 0) break;
        paired[bi] = paired[bj] = true;
        const auto a = std::make_pair(ends[bi].branch, ends[bi].at_start);
        const auto b = std::make_pair(ends[bj].branch, ends[bj].at_start);
        partner[a] = b;
        partner[b] = a;
        ++report.continued_junctions;
      }
    }
  }
  // Walk chains: start at a branch end that has no partner (or any branch of a chain loop).
  std::vector<bool> used(all.size(), false);
  std::vector<Chain> chains;
  auto follow = [&](std::size_t first, bool enter_at_start) {
    Chain c;
    std::size_t b = first;
    bool forward = enter_at_start;  // walk branch b from its start when true
    while (true) {
      used[b] = true;
      const auto& pts = all[b].points;
      if (forward) {
        c.points.insert(c.points.end(), pts.begin() + (c.points.empty() ? 0 : 1), pts.end());
      } else {
        c.points.insert(c.points.end(), pts.rbegin() + (c.points.empty() ? 0 : 1), pts.rend());
      }
      const auto exit = std::make_pair(b, !forward);  // the end we leave b by
      const auto it = partner.find(exit);
      if (it == partner.end() || used[it->second.first]) {
        if (it != partner.end() && it->second.first == first) c.closed = c.points.front() == c.points.back();
        break;
      }
      b = it->second.first;
      forward = it->second.second;
    }
    return c;
  };
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (used[i]) continue;
    if (all[i].closed) {
      used[i] = true;
      chains.push_back({all[i].points, true, 0});
      continue;
    }
    const bool start_free = !partner.count({i, true}), end_free = !partner.count({i, false});
    if (start_free) {
      chains.push_back(follow(i, true));
    } else if (end_free) {
      chains.push_back(follow(i, false));
    }
  }
  for (std::size_t i = 0; i < all.size(); ++i)
    if (!used[i]) chains.push_back(follow(i, true));  // chains that close on themselves
  for (auto& c : chains) {
    c.junction_ends = (degree[c.points.front()] >= 3 ? 1 : 0) + (degree[c.points.back()] >= 3 ? 1 : 0);
    if (c.closed) c.junction_ends = 0;
  }
  return chains;
}

// The closest point of `curve` to x (dense sampling, then golden-section refinement).
Vec3d closest_on(const BSplineCurve& curve, const Vec3d& x) {
  const int samples = 200;
  double best_u = curve.start(), best = INFINITY;
  for (int k = 0; k <= samples; ++k) {
    const double u = curve.start() + (curve.end() - curve.start()) * k / samples;
    const double d = (evaluate(curve, u) - x).squaredNorm();
    if (d < best) {
      best = d;
      best_u = u;
    }
  }
  const double h = (curve.end() - curve.start()) / samples;
  double lo = std::max(curve.start(), best_u - h), hi = std::min(curve.end(), best_u + h);
  for (int it = 0; it < 40; ++it) {
    const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
    if ((evaluate(curve, m1) - x).squaredNorm() < (evaluate(curve, m2) - x).squaredNorm()) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return evaluate(curve, 0.5 * (lo + hi));
}

// The median of the finite turns[first, first + count) (NaN when none): a line's fold.
double median_turn(const std::vector<float>& turns, std::size_t first, std::size_t count) {
  std::vector<float> t;
  for (std::size_t q = first; q < first + count && q < turns.size(); ++q)
    if (std::isfinite(turns[q])) t.push_back(turns[q]);
  if (t.empty()) return NAN;
  return upper_median(t);
}

// Returns the number of corners kept.
std::size_t smooth(FeatureLine& line, const std::vector<Vec3d>& points, double points_per_control,
                   const features_detail::LineCorners& corners) {
  features_detail::SmoothedLine smoothed = features_detail::smooth_line(points, points_per_control, corners);
  line.spline = std::move(smoothed.spline);
  line.polyline = std::move(smoothed.polyline);
  return smoothed.corners;
}

}  // namespace

void validate(const FeatureLineOptions& o, const char* function) {
  const std::string f(function);
  auto check = [&](bool ok, const char* name, double value, const char* rule) {
    if (!ok) throw Error(f + ": " + name + "=" + format_number(value) + " " + rule);
  };
  auto finite = [](double v) { return std::isfinite(v); };
  check(o.sigma >= 0 && finite(o.sigma), "sigma", o.sigma, "must be >= 0 (0: automatic)");
  // Lengths are multiples of the spacing; bounded, so that no parameter can make a radius query
  // return the whole cloud.
  check(o.slice_spacings > 0 && o.slice_spacings <= 100, "slice_spacings", o.slice_spacings, "must be in (0, 100]");
  check(o.max_axis_angle_deg > 0 && o.max_axis_angle_deg <= 90, "max_axis_angle_deg", o.max_axis_angle_deg, "must be in (0, 90]");
  check(o.crest_radius_slices > 0 && o.crest_radius_slices <= 20, "crest_radius_slices", o.crest_radius_slices, "must be in (0, 20]");
  check(o.max_link_slices > 0 && o.max_link_slices <= 20, "max_link_slices", o.max_link_slices, "must be in (0, 20]");
  check(o.min_line_spacings >= 0 && finite(o.min_line_spacings), "min_line_spacings", o.min_line_spacings, "must be >= 0");
  check(o.min_branch_spacings >= 0 && finite(o.min_branch_spacings), "min_branch_spacings", o.min_branch_spacings, "must be >= 0");
  check(o.min_line_fraction >= 0 && o.min_line_fraction < 1, "min_line_fraction", o.min_line_fraction, "must be in [0, 1)");
  check(o.min_branch_fraction >= 0 && o.min_branch_fraction < 1, "min_branch_fraction", o.min_branch_fraction, "must be in [0, 1)");
  check(o.strong_factor >= 0 && finite(o.strong_factor), "strong_factor", o.strong_factor, "must be >= 0 (0: off)");
  check(o.min_strong_spacings >= 0 && finite(o.min_strong_spacings), "min_strong_spacings", o.min_strong_spacings, "must be >= 0");
  check(o.thin_radius_slices >= 0 && o.thin_radius_slices <= 20, "thin_radius_slices", o.thin_radius_slices, "must be in [0, 20]");
  check(o.junction_merge_slices >= 0 && o.junction_merge_slices <= 50, "junction_merge_slices", o.junction_merge_slices, "must be in [0, 50]");
  check(o.min_cycle_slices >= 0 && finite(o.min_cycle_slices), "min_cycle_slices", o.min_cycle_slices, "must be >= 0");
  check(o.close_step_slices > 0 && o.close_step_slices <= 20, "close_step_slices", o.close_step_slices, "must be in (0, 20]");
  check(o.close_max_slices > 0 && o.close_max_slices <= 1000, "close_max_slices", o.close_max_slices, "must be in (0, 1000]");
  check(o.close_min_sigma >= 0 && finite(o.close_min_sigma), "close_min_sigma", o.close_min_sigma, "must be >= 0 (0: off)");
  check(o.close_max_weak_slices >= 0 && finite(o.close_max_weak_slices), "close_max_weak_slices", o.close_max_weak_slices, "must be >= 0");
  check(o.sharp >= 0 && finite(o.sharp), "sharp", o.sharp, "must be >= 0 (0: by the turn across the line)");
  check(o.sharp_turn_deg >= 0 && o.sharp_turn_deg <= 180, "sharp_turn_deg", o.sharp_turn_deg, "must be in [0, 180]");
  check(o.sharp_factor > 0 && finite(o.sharp_factor), "sharp_factor", o.sharp_factor, "must be positive");
  check(o.junction_angle_deg >= 0 && o.junction_angle_deg < 90, "junction_angle_deg", o.junction_angle_deg, "must be in [0, 90)");
  check(o.points_per_control >= 1 && finite(o.points_per_control), "points_per_control", o.points_per_control, "must be >= 1");
  check(o.corner_turn_deg >= 0 && o.corner_turn_deg < 180, "corner_turn_deg", o.corner_turn_deg, "must be in [0, 180) (0: off)");
  check(o.max_off_surface >= 0 && finite(o.max_off_surface), "max_off_surface", o.max_off_surface, "must be >= 0 (0: not tested)");
  check(o.face_turn_sigmas >= 0 && finite(o.face_turn_sigmas), "face_turn_sigmas", o.face_turn_sigmas, "must be >= 0 (0: not tested)");
  check(o.duplicate_spacings >= 0 && finite(o.duplicate_spacings), "duplicate_spacings", o.duplicate_spacings, "must be >= 0 (0: kept)");
  check(o.corner_straight >= 0 && finite(o.corner_straight), "corner_straight", o.corner_straight, "must be >= 0 (0: not tested)");
  check(o.noise >= 0 && finite(o.noise), "noise", o.noise, "must be >= 0 (0: not denoised)");
  check(o.ring.inner_spacings >= 0 && o.ring.outer_spacings > o.ring.inner_spacings && o.ring.outer_spacings <= 50,
        "ring.outer_spacings", o.ring.outer_spacings, "must exceed ring.inner_spacings >= 0 and be at most 50");
  validate(o.facet_stripes, function);
  validate(o.land_split, function);
  if (o.axes == "local") return;
  if (o.axes.empty()) throw Error(f + ": axes is empty (expected local, or letters of xyz)");
  for (char c : o.axes)
    if (c != 'x' && c != 'y' && c != 'z') throw Error(f + ": axes='" + o.axes + "' must be local or letters of xyz");
}

FeatureLines extract_feature_lines(const FeatureInput& input, const KdTree& tree, double spacing,
                                   const FeatureLineOptions& o, const ProgressFn& progress) {
  validate(input, "extract_feature_lines");
  validate(o, "extract_feature_lines");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("extract_feature_lines: spacing=" + format_number(spacing) + " must be positive and finite");
  if (tree.size() != input.size)
    throw Error("extract_feature_lines: the tree has " + std::to_string(tree.size()) + " points, the input " +
                std::to_string(input.size));
  FeatureLines out;
  FeatureLineReport& rep = out.report;
  rep.spacing = spacing;
  rep.slice = o.slice_spacings * spacing;
  for (std::size_t i = 0; i < input.size; ++i)
    rep.estimated_points += std::isfinite(feature_curvature(input.k1[i], input.k2[i]));
  if (rep.estimated_points == 0) {
    rep.automatic_sigma = !(o.sigma > 0);
    rep.sigma = o.sigma;
    return out;  // nothing has a curvature (a line of points, a degenerate cloud): no lines
  }
  const bool local = o.axes == "local";
  report(progress, "strength", 0.0);
  std::vector<float> signed_strength;
  if (o.prominence) {
    signed_strength = feature_prominence(input, tree, spacing, o.ring);
  } else {
    signed_strength.resize(input.size);
    for (std::size_t i = 0; i < input.size; ++i) signed_strength[i] = feature_curvature(input.k1[i], input.k2[i]);
  }
  if (o.sigma > 0) {
    rep.sigma = o.sigma;
  } else {
    rep.sigma_choice = automatic_sigma(input, spacing, o.automatic);
    rep.sigma = rep.sigma_choice.sigma;
    rep.automatic_sigma = true;
  }
  rep.sharp = o.sharp > 0 ? o.sharp : o.sharp_factor * rep.sigma;
  const double diagonal = o.min_line_fraction > 0 || o.min_branch_fraction > 0 ? bounding_box(tree.cloud()).diagonal() : 0;
  const double min_line = std::max(o.min_line_spacings * spacing, o.min_line_fraction * diagonal);
  const double min_branch = std::max(o.min_branch_spacings * spacing, o.min_branch_fraction * diagonal);
  std::vector<Vec3f> positions(input.positions, input.positions + input.size);
  std::vector<float> strength(input.size);
  std::vector<Vec3f> direction(input.size);
  for (std::size_t i = 0; i < input.size; ++i) {
    direction[i] = line_direction(input, i);
    if (!direction[i].allFinite()) direction[i] = Vec3f::Zero();
    const float k = std::abs(signed_strength[i]);
    strength[i] = std::isfinite(k) ? k : 0.f;
  }

  LineGrowingOptions grow;
  grow.slice = rep.slice;
  grow.max_axis_angle_deg = o.max_axis_angle_deg;
  CrestOptions crest;
  crest.slice = rep.slice;
  crest.suppress_radius = o.crest_radius_slices * rep.slice;
  crest.max_angle_deg = o.max_axis_angle_deg;
  crest.max_link = o.max_link_slices * rep.slice;
  if (o.max_off_surface > 0) crest.max_off_surface = o.max_off_surface * spacing + 3 * o.noise;
  // Crest points of both types at once: a valley point beside a stronger ridge is the fit's
  // overshoot next to the crease (and the other way round), not a line of its own.
  std::vector<std::uint32_t> all_crests;
  if (local) {
    std::vector<std::uint32_t> all = feature_points(signed_strength, FeatureType::ridge, rep.sigma);
    const std::vector<std::uint32_t> valleys = feature_points(signed_strength, FeatureType::valley, rep.sigma);
    all.insert(all.end(), valleys.begin(), valleys.end());
    std::sort(all.begin(), all.end());
    all_crests = crest_points(input, signed_strength, all, crest);
  }
  // What the surface turns by across a line on a face: a line that turns no more is no fold.
  if (local && o.place_on_crease && o.face_turn_sigmas > 0)
    rep.face_turn = face_turn(input, tree, spacing, signed_strength, rep.sigma, crest, o.face_turn_sigmas);
  const auto flat = [&](double turn_deg) { return rep.face_turn.threshold_deg > 0 && turn_deg < rep.face_turn.threshold_deg; };
  for (FeatureType type : {FeatureType::ridge, FeatureType::valley}) {
    const double base = type == FeatureType::ridge ? 0.0 : 0.5;
    auto t0 = std::chrono::steady_clock::now();
    report(progress, "growing", base);
    const std::vector<std::uint32_t> points = feature_points(signed_strength, type, rep.sigma);
    (type == FeatureType::ridge ? rep.ridge_points : rep.valley_points) = points.size();
    FeatureGraph graph;
    if (local) {
      std::vector<std::uint32_t> crests;
      for (std::uint32_t i : all_crests)
        if ((signed_strength[i] > 0) == (type == FeatureType::ridge)) crests.push_back(i);
      (type == FeatureType::ridge ? rep.ridge_crests : rep.valley_crests) = crests.size();
      graph = link_crest_points(input, crests, crest);
    } else {
      graph = grow_lines(input, points, o.axes, grow);
    }
    rep.seconds_growing += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    report(progress, "cleaning", base + 0.2);
    graph = thin(graph, positions, strength, direction, o.thin_radius_slices * rep.slice, 0.5 * rep.slice,
                 o.min_cycle_slices * rep.slice);
    merge_close_junctions(graph, positions, strength, o.junction_merge_slices * rep.slice);
    PruneOptions pruning;
    pruning.min_line = min_line;
    pruning.min_branch = min_branch;
    pruning.strong = o.strong_factor * rep.sigma;
    pruning.min_strong_line = o.min_strong_spacings * spacing;
    prune(graph, positions, pruning, &strength);
    // Spurs off the crease go before closing, so that closing extends the line from the crease.
    if (local && o.place_on_crease && o.trim_off_crease) {
      const std::size_t trimmed =
          features_detail::trim_off_crease_ends(graph, input, tree, spacing, signed_strength, points, rep.sigma, crest);
      rep.trimmed_points += trimmed;
      if (trimmed > 0) prune(graph, positions, pruning, &strength);
    }
    rep.seconds_cleaning += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    report(progress, "closing", base + 0.3);
    if (o.close_open_ends && !graph.edges.empty()) {
      LineClosingOptions c;
      c.step = o.close_step_slices * rep.slice;
      c.max_length = o.close_max_slices * rep.slice;
      c.slice = rep.slice;
      c.off_cloud = 3 * spacing;
      c.min_curvature = o.close_min_sigma * rep.sigma;
      c.sign = type == FeatureType::ridge ? 1 : -1;
      c.max_weak = o.close_max_weak_slices * rep.slice;
      const ClosingResult closed = close_open_ends(graph, input, tree, c);
      rep.closed_ends += closed.closed;
      rep.open_ends += closed.open;
    }
    merge_close_junctions(graph, positions, strength, o.junction_merge_slices * rep.slice);
    prune(graph, positions, pruning, &strength);
    rep.seconds_modification += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    report(progress, "smoothing", base + 0.4);
    std::vector<Chain> chains = assemble(graph, positions, o, rep.slice, rep);
    if (local && o.facet_stripes.max_turn_deg > 0 && chains.size() >= 3) {
      std::vector<std::vector<std::uint32_t>> lines;
      for (const Chain& c : chains) lines.push_back(c.points);
      const std::vector<bool> facet = facet_stripes(input, tree, spacing, lines, o.facet_stripes);
      rep.facet_stripes += remove_chains(chains, [&](std::size_t c) { return facet[c]; });
    }
    // Lines along the border of an open scan: surface on one side of most of their points.
    if (local && o.drop_open_borders && !chains.empty()) {
      std::vector<std::uint32_t> at;
      for (const Chain& c : chains) at.insert(at.end(), c.points.begin(), c.points.end());
      const std::vector<std::uint8_t> border = features_detail::at_open_border(input, tree, spacing, at, crest);
      std::vector<bool> gone(chains.size());
      std::size_t offset = 0;
      for (std::size_t c = 0; c < chains.size(); ++c) {
        const std::size_t n = chains[c].points.size();
        const auto first = border.begin() + static_cast<std::ptrdiff_t>(offset);
        gone[c] = 2 * static_cast<std::size_t>(std::count(first, first + static_cast<std::ptrdiff_t>(n), 1)) >= n;
        offset += n;
      }
      rep.border_lines += remove_chains(chains, [&](std::size_t c) { return gone[c]; });
    }
    // Lines on a narrow flat between two creases: the two creases' lines instead (their points
    // are on the creases already, so they are not placed).
    std::vector<LandLines> lands(chains.size());
    if (local && o.split_lands && !chains.empty()) {
      std::vector<std::vector<std::uint32_t>> lines;
      for (const Chain& c : chains) lines.push_back(c.points);
      LandSplitOptions land = o.land_split;
      land.noise = o.noise;
      lands = split_lands(input, tree, spacing, type == FeatureType::ridge ? 1 : -1, lines, land);
    }
    const auto is_split = [&](std::size_t ci) { return !lands[ci].left.empty(); };
    // Where each line point is drawn: on the crease between the samples (local), or on the
    // sample itself (the paper). One call for all lines of the type, so that the feature points'
    // tree is built once.
    std::vector<std::uint32_t> all_line_points;
    for (std::size_t ci = 0; ci < chains.size(); ++ci)
      if (!is_split(ci)) all_line_points.insert(all_line_points.end(), chains[ci].points.begin(), chains[ci].points.end());
    std::vector<Vec3d> all_placed;
    std::vector<float> all_turn;
    std::vector<std::uint8_t> all_off;
    if (local && o.place_on_crease) {
      all_placed = place_on_crease(input, tree, spacing, signed_strength, points, rep.sigma, all_line_points, crest, &all_turn,
                                   &all_off);
    } else {
      for (std::uint32_t p : all_line_points) all_placed.push_back(positions[p].cast<double>());
    }
    const auto mean_strength = [&](const Chain& c) {
      double sum = 0;
      for (std::uint32_t p : c.points) sum += strength[p];
      return sum / static_cast<double>(c.points.size());
    };
    // Sharp where the surface folds (the turn across the line); the paper's K(l) rule when asked
    // for, or where no turn was measured.
    const auto sharp = [&](const FeatureLine& line) {
      return o.sharp > 0 || !std::isfinite(line.turn_deg) ? line.mean_curvature > rep.sharp
                                                          : line.turn_deg >= o.sharp_turn_deg;
    };
    // Corners where creases meet at an angle stay corners (local mode; the paper's one smooth fit).
    features_detail::LineCorners corners;
    if (local && o.corner_turn_deg > 0) corners.window = 2 * rep.slice;
    corners.min_turn_deg = o.corner_turn_deg;
    corners.max_straight_rms = o.corner_straight;
    corners.min_offset = 3 * o.noise;
    const std::vector<std::uint32_t> degree = degrees(graph);  // a chain end on a junction: >= 3
    const std::size_t first = out.lines.size();
    std::vector<std::vector<Vec3d>> placed_points;  // per line of this type, for the refit below
    std::vector<std::size_t> line_corners;          // and the corners its spline keeps
    std::size_t offset = 0;
    for (std::size_t ci = 0; ci < chains.size(); ++ci) {
      const Chain& c = chains[ci];
      if (is_split(ci)) {
        ++rep.land_splits;
        for (int side = 0; side < 2; ++side) {
          FeatureLine line;
          line.type = type;
          line.closed = c.closed;
          const std::vector<Vec3d>& at = side == 0 ? lands[ci].left : lands[ci].right;
          // The sample nearest each point of the crease stands for it.
          for (const Vec3d& x : at) {
            std::uint32_t nearest = 0;
            float d2 = 0;
            if (tree.knn(x.cast<float>(), 1, &nearest, &d2) == 1 &&
                (line.points.empty() || line.points.back() != nearest))
              line.points.push_back(nearest);
          }
          line.mean_curvature = mean_strength(c);
          line.turn_deg = side == 0 ? lands[ci].left_turn_deg : lands[ci].right_turn_deg;
          line.sharp = sharp(line);
          placed_points.push_back(at);
          line_corners.push_back(smooth(line, placed_points.back(), o.points_per_control, corners));
          out.lines.push_back(std::move(line));
        }
        continue;
      }
      FeatureLine line;
      line.type = type;
      line.closed = c.closed;
      line.points = c.points;
      line.junction_ends = c.junction_ends;
      line.mean_curvature = mean_strength(c);
      line.turn_deg = median_turn(all_turn, offset, c.points.size());
      if (flat(line.turn_deg)) {  // NaN (not measured) compares false: kept
        ++rep.flat_lines;
        offset += c.points.size();
        continue;
      }
      line.sharp = sharp(line);
      placed_points.emplace_back(all_placed.begin() + static_cast<std::ptrdiff_t>(offset),
                                 all_placed.begin() + static_cast<std::ptrdiff_t>(offset + c.points.size()));
      if (o.trim_off_crease && !c.closed && all_off.size() >= offset + c.points.size()) {
        // Free ends still beside the crease (where closing extended from them): cut back to it;
        // a line beside it all along goes.
        std::size_t from = 0, to = c.points.size();
        const auto beside = [&](std::size_t k) { return all_off[offset + k] != 0; };
        if (degree[c.points.front()] < 3)
          while (to > from && beside(from)) ++from;
        if (degree[c.points.back()] < 3)
          while (to > from && beside(to - 1)) --to;
        rep.trimmed_points += c.points.size() - (to - from);
        if (to - from < 2) {  // beside the crease all along: no line
          placed_points.pop_back();
          offset += c.points.size();
          continue;
        }
        if (from > 0 || to < c.points.size()) {
          const auto f = static_cast<std::ptrdiff_t>(from), t = static_cast<std::ptrdiff_t>(to);
          line.points.assign(c.points.begin() + f, c.points.begin() + t);
          std::vector<Vec3d>& pp = placed_points.back();
          pp = std::vector<Vec3d>(pp.begin() + f, pp.begin() + t);
        }
      }
      offset += c.points.size();
      line_corners.push_back(smooth(line, placed_points.back(), o.points_per_control, corners));
      out.lines.push_back(std::move(line));
    }
    // Lines that end on a junction in the middle of a continued line: move that end onto the
    // continued line's spline and refit, so the network stays joined (the paper's B.8 keeps ends
    // joined by splitting everything at junctions; continuing lines need this instead).
    std::map<std::uint32_t, std::size_t> through;  // junction point -> line that runs through it
    for (std::size_t i = first; i < out.lines.size(); ++i) {
      const auto& pts = out.lines[i].points;
      for (std::size_t k = 1; k + 1 < pts.size(); ++k) through[pts[k]] = i;
    }
    for (std::size_t i = first; i < out.lines.size(); ++i) {
      FeatureLine& line = out.lines[i];
      if (line.spline.empty() || line.closed || line.junction_ends == 0) continue;
      std::vector<Vec3d> pts = placed_points[i - first];
      bool moved = false;
      for (int end = 0; end < 2; ++end) {
        const std::uint32_t p = end == 0 ? line.points.front() : line.points.back();
        const auto it = through.find(p);
        if (it == through.end() || it->second == i || out.lines[it->second].spline.empty()) continue;
        Vec3d& tip = end == 0 ? pts.front() : pts.back();
        tip = closest_on(out.lines[it->second].spline, tip);
        moved = true;
      }
      if (moved) line_corners[i - first] = smooth(line, pts, o.points_per_control, corners);
    }
    // The same crease drawn twice (two crest chains placed onto it): the shorter copy goes.
    if (local && o.duplicate_spacings > 0 && out.lines.size() > first + 1) {
      std::vector<std::vector<Vec3d>> drawn;
      for (std::size_t i = first; i < out.lines.size(); ++i) drawn.push_back(out.lines[i].polyline);
      const std::vector<bool> twice = features_detail::duplicate_lines(drawn, o.duplicate_spacings * spacing, 0.9);
      std::size_t kept = first;
      for (std::size_t i = first; i < out.lines.size(); ++i) {
        if (twice[i - first]) {
          ++rep.duplicate_lines;
          continue;
        }
        if (kept != i) {
          out.lines[kept] = std::move(out.lines[i]);
          line_corners[kept - first] = line_corners[i - first];
        }
        ++kept;
      }
      out.lines.resize(kept);
      line_corners.resize(kept - first);
    }
    for (std::size_t n : line_corners) rep.corners += n;
    rep.seconds_smoothing += seconds_since(t0);
  }
  report(progress, "smoothing", 1.0);
  return out;
}

}  // namespace cloudcurves
