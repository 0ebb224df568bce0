// Drawing curves onto the cloud: Definitions 2, 3, 5 and 6 of method.md A.5-A.7, with Definition 4
// (smooth_projection) for the smooth modes (see draw/draw_curve.h).
#include <cloudcurves/draw/draw_curve.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/draw/smooth_projection.h>
#include <cloudcurves/spline/discretise.h>
#include <cloudcurves/spline/interpolate.h>

#include "ray_projector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace cloudcurves {

DesignPolyline design_from_rays(const std::vector<Ray>& rays) {
  DesignPolyline design;
  design.vertices.reserve(rays.size());
  design.directions.reserve(rays.size());
  for (const Ray& ray : rays) {
    design.vertices.push_back(ray.origin);
    design.directions.push_back(ray.direction);
  }
  return design;
}

namespace {

constexpr std::size_t npos = DrawnCurve::npos;
const char* const kFn = "draw_curve";

// A node of the curve under construction: a projected point with the ray direction it came from.
struct Node {
  Vec3d point;
  Vec3d direction;  // unit
  ProjectionStatus status = ProjectionStatus::converged;
  std::size_t vertex = npos;  // the design vertex it projects, if any
  bool gap_before = false;    // nodes between the previous node and this one missed
};

void require(bool ok, const char* name, double value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << kFn << ": options." << name << "=" << value << " " << what;
  throw Error(msg.str());
}

void validate_options(const DrawOptions& o) {
  const auto finite_nonneg = [](double v) { return v >= 0 && std::isfinite(v); };
  require(o.samples_per_segment >= 1, "samples_per_segment", o.samples_per_segment, "must be at least 1");
  require(finite_nonneg(o.step_spacings), "step_spacings", o.step_spacings, "must be finite and not negative");
  require(finite_nonneg(o.eps_spacings), "eps_spacings", o.eps_spacings, "must be finite and not negative");
  require(finite_nonneg(o.min_length_spacings), "min_length_spacings", o.min_length_spacings,
          "must be finite and not negative");
  require(o.max_depth >= 0 && o.max_depth <= 40, "max_depth", o.max_depth, "must be in 0..40");
  require(o.gamma >= 0 && o.gamma <= 1, "gamma", o.gamma, "must be in [0, 1]");
  require(o.degree >= 1 && o.degree <= kMaxSplineDegree, "degree", o.degree, "must be in 1..15");
  require(o.chord_tolerance_spacings > 0 && std::isfinite(o.chord_tolerance_spacings), "chord_tolerance_spacings",
          o.chord_tolerance_spacings, "must be positive and finite");
  require(o.max_segment_spacings > 0, "max_segment_spacings", o.max_segment_spacings,
          "must be positive (infinity: no limit)");
  require(o.max_turn_deg > 0 && o.max_turn_deg <= 180, "max_turn_deg", o.max_turn_deg, "must be in (0, 180]");
  require(o.max_nodes >= 2, "max_nodes", static_cast<double>(o.max_nodes), "must be at least 2");
  require(std::isfinite(o.standoff_spacings), "standoff_spacings", o.standoff_spacings, "must be finite");
}

// Unit directions, one per vertex. Throws for every bad input of the design.
std::vector<Vec3d> validate_design(const DesignPolyline& design) {
  const std::size_t n = design.vertices.size();
  if (n < 2) throw Error(std::string(kFn) + ": design has " + std::to_string(n) + " vertices, needs at least 2");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = "design.vertices[" + std::to_string(i) + "]";
    if (!design.vertices[i].allFinite())
      throw Error(std::string(kFn) + ": " + at + "=" + format_point(design.vertices[i]) + " is not finite");
    if (i > 0 && design.vertices[i] == design.vertices[i - 1])
      throw Error(std::string(kFn) + ": " + at + "=" + format_point(design.vertices[i]) + " repeats design.vertices[" +
                  std::to_string(i - 1) + "]");
  }
  const std::size_t nd = design.directions.size();
  if (nd != 1 && nd != n)
    throw Error(std::string(kFn) + ": design has " + std::to_string(nd) + " directions for " + std::to_string(n) +
                " vertices (needs 1 or one per vertex)");
  std::vector<Vec3d> unit(n);
  for (std::size_t i = 0; i < nd; ++i) {
    const Vec3d& d = design.directions[i];
    const double norm = d.norm();
    if (!d.allFinite() || !(norm > 0) || !std::isfinite(norm))
      throw Error(std::string(kFn) + ": design.directions[" + std::to_string(i) + "]=" + format_point(d) +
                  " is zero or not finite");
    unit[i] = d / norm;
  }
  if (nd == 1) std::fill(unit.begin() + 1, unit.end(), unit[0]);
  // cos(170 deg): beyond it the mean of two directions is too short to normalise reliably.
  const double min_cos = std::cos(170.0 * M_PI / 180.0);
  for (std::size_t i = 1; i < nd; ++i)
    if (unit[i].dot(unit[i - 1]) < min_cos)
      throw Error(std::string(kFn) + ": design.directions[" + std::to_string(i) + "] and design.directions[" +
                  std::to_string(i - 1) + "] are more than 170 degrees apart (their interpolation would vanish)");
  return unit;
}

// Unit vector, or NaN when the vector is (nearly) zero.
Vec3d normalised_or_nan(const Vec3d& v) {
  const double norm = v.norm();
  if (!(norm > 1e-9) || !std::isfinite(norm)) return Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return v / norm;
}

// The projector of the draw_curve_with call running on this thread (null: project_points).
thread_local const draw_detail::RayProjector* active_projector = nullptr;

// Projects rays whose direction may be NaN (no usable direction: counted as a miss).
std::vector<ProjectionResult> project_all(const ProjectionContext& context, const std::vector<Ray>& rays,
                                          const ProjectionOptions& options) {
  std::vector<Ray> valid;
  std::vector<std::size_t> where;
  valid.reserve(rays.size());
  where.reserve(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (rays[i].direction.allFinite()) {
      valid.push_back(rays[i]);
      where.push_back(i);
    }
  std::vector<ProjectionResult> results(rays.size());  // default: miss, NaN point
  if (valid.empty()) return results;
  std::vector<ProjectionResult> got =
      active_projector ? (*active_projector)(valid, options) : project_points(context, valid, options);
  for (std::size_t j = 0; j < got.size(); ++j) results[where[j]] = got[j];
  return results;
}

bool hit(const ProjectionResult& r) { return r.status != ProjectionStatus::miss && r.point.allFinite(); }

// Adds node candidates in order, dropping misses and remembering the gaps they leave.
class NodeChain {
 public:
  explicit NodeChain(std::size_t& missed) : missed_(missed) {}
  void add(const Node& node) {
    Node n = node;
    n.gap_before = n.gap_before || pending_gap_;
    if (nodes_.empty()) n.gap_before = false;  // nothing to bridge before the first node
    pending_gap_ = false;
    nodes_.push_back(n);
  }
  void miss() {
    ++missed_;
    pending_gap_ = true;
  }
  // Adds the result of projecting `ray` (direction unit or NaN).
  void add(const Ray& ray, const ProjectionResult& result, std::size_t vertex = npos) {
    if (!hit(result)) return miss();
    add(Node{result.point, ray.direction, result.status, vertex, false});
  }
  std::vector<Node>& nodes() { return nodes_; }

 private:
  std::vector<Node> nodes_;
  std::size_t& missed_;
  bool pending_gap_ = false;
};

// The projections of the design vertices that hit (the pp_i of method.md A.5).
std::vector<Node> project_vertices(const ProjectionContext& context, const DesignPolyline& design,
                                   const std::vector<Vec3d>& directions, const ProjectionOptions& options,
                                   std::size_t& missed) {
  std::vector<Ray> rays(design.vertices.size());
  for (std::size_t i = 0; i < rays.size(); ++i) rays[i] = {design.vertices[i], directions[i]};
  const std::vector<ProjectionResult> results = project_all(context, rays, options);
  NodeChain chain(missed);
  for (std::size_t i = 0; i < rays.size(); ++i) chain.add(rays[i], results[i], i);
  return std::move(chain.nodes());
}

// Definition 2: q(u) = (1-u) pp_a + u pp_b, n(u) = normalised (1-u) n_a + u n_b.
std::vector<Node> explicit_nodes(const ProjectionContext& context, const std::vector<Node>& anchors,
                                 const DrawOptions& options, std::size_t& missed, bool& capped) {
  if (anchors.size() < 2) return anchors;
  const double step = options.step_spacings * context.spacing();
  std::vector<std::size_t> pieces(anchors.size() - 1);
  std::size_t total = 1;
  for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
    const double length = (anchors[i + 1].point - anchors[i].point).norm();
    const double want = step > 0 ? std::ceil(length / step) : static_cast<double>(options.samples_per_segment);
    pieces[i] = static_cast<std::size_t>(std::clamp(want, 1.0, 1e12));
    total += pieces[i];
  }
  if (total > options.max_nodes) {
    // Thin every edge by the same factor.
    capped = true;
    const double scale = static_cast<double>(options.max_nodes - 1) / static_cast<double>(total - 1);
    for (auto& p : pieces) p = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(p * scale)));
  }
  std::vector<Ray> rays;
  for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
    const Node &a = anchors[i], &b = anchors[i + 1];
    for (std::size_t j = 1; j < pieces[i]; ++j) {
      const double u = static_cast<double>(j) / static_cast<double>(pieces[i]);
      rays.push_back({(1 - u) * a.point + u * b.point, normalised_or_nan((1 - u) * a.direction + u * b.direction)});
    }
  }
  const std::vector<ProjectionResult> results = project_all(context, rays, options.projection);
  NodeChain chain(missed);
  std::size_t r = 0;
  for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
    Node a = anchors[i];
    // A design vertex that missed left a gap flag on the next anchor; once the edge is sampled,
    // only misses of the samples themselves (holes under the edge) make gaps.
    if (i > 0 && pieces[i - 1] > 1) a.gap_before = false;
    chain.add(a);
    for (std::size_t j = 1; j < pieces[i]; ++j, ++r) chain.add(rays[r], results[r]);
  }
  Node last = anchors.back();
  if (pieces.back() > 1) last.gap_before = false;
  chain.add(last);
  return std::move(chain.nodes());
}

// Definition 3: recursive midpoint subdivision, one level at a time (each level's midpoints are
// projected together, in parallel).
std::vector<Node> subdivided_nodes(const ProjectionContext& context, const std::vector<Node>& anchors,
                                   const DrawOptions& options, std::size_t& missed, bool& capped) {
  std::vector<Node> nodes = anchors;
  if (nodes.size() < 2) return nodes;
  const double eps = options.eps_spacings * context.spacing();
  const double min_length = options.min_length_spacings * context.spacing();
  std::vector<char> terminal(nodes.size() - 1, 0);  // per segment [k, k+1]; step 1: none is
  std::vector<Ray> rays;
  std::vector<std::size_t> active;
  for (int depth = 0;; ++depth) {
    active.clear();
    for (std::size_t k = 0; k < terminal.size(); ++k)
      if (!terminal[k]) active.push_back(k);
    if (active.empty()) break;
    if (depth >= options.max_depth || nodes.size() + active.size() > options.max_nodes) {
      capped = true;  // stop everywhere rather than refine only the start of the curve
      break;
    }
    rays.resize(active.size());
    for (std::size_t j = 0; j < active.size(); ++j) {
      const Node &a = nodes[active[j]], &b = nodes[active[j] + 1];
      rays[j] = {0.5 * (a.point + b.point), normalised_or_nan(a.direction + b.direction)};
    }
    const std::vector<ProjectionResult> results = project_all(context, rays, options.projection);
    std::vector<Node> next;
    std::vector<char> next_terminal;
    next.reserve(nodes.size() + active.size());
    next_terminal.reserve(terminal.size() + active.size());
    std::size_t j = 0;
    for (std::size_t k = 0; k < terminal.size(); ++k) {
      next.push_back(nodes[k]);
      if (terminal[k]) {
        next_terminal.push_back(1);
        continue;
      }
      const Ray& ray = rays[j];
      const ProjectionResult& r = results[j++];
      if (!hit(r)) {
        // No cloud under the midpoint: keep the chord as a bridge, final.
        ++missed;
        nodes[k + 1].gap_before = true;
        next_terminal.push_back(1);
        continue;
      }
      const Vec3d& m_star = r.point;
      nodes[k + 1].gap_before = false;  // as in explicit_nodes: the split decides about holes
      const bool on_cloud = (m_star - ray.origin).norm() < eps;  // step 3
      next.push_back(Node{m_star, ray.direction, r.status, npos, false});
      next_terminal.push_back(on_cloud || (m_star - nodes[k].point).norm() < min_length);       // step 4
      next_terminal.push_back(on_cloud || (nodes[k + 1].point - m_star).norm() < min_length);
    }
    next.push_back(nodes.back());
    nodes = std::move(next);
    terminal = std::move(next_terminal);
  }
  return nodes;
}

// Definition 4 on a node chain: rays from each node's projection along its direction with t* = 0,
// so t is the signed offset from the projection; the ends (and the vertices if asked) stay fixed.
std::vector<double> smooth_nodes(std::vector<Node>& nodes, const DrawOptions& options) {
  std::vector<double> offsets(nodes.size(), 0.0);
  if (nodes.size() < 3) return offsets;
  std::vector<Ray> rays(nodes.size());
  std::vector<bool> fixed(nodes.size(), false);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    rays[k] = {nodes[k].point, nodes[k].direction};
    fixed[k] = options.fix_vertices && nodes[k].vertex != npos;
  }
  const SmoothProjection s = smooth_projection(rays, std::vector<double>(nodes.size(), 0.0), options.gamma, fixed);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    nodes[k].point = s.points[k];
    offsets[k] = s.t[k];
  }
  return offsets;
}

// Definition 4 around a closed loop (nodes.back() repeats nodes.front()): the loop's nodes with
// smooth_projection_closed's cyclic system; the vertices' nodes fixed if asked.
std::vector<double> smooth_nodes_closed(std::vector<Node>& nodes, const DrawOptions& options) {
  std::vector<double> offsets(nodes.size(), 0.0);
  const std::size_t m = nodes.size() - 1;  // nodes of the loop
  if (m < 3) return offsets;
  std::vector<Ray> rays(m);
  std::vector<bool> fixed(m, false);
  for (std::size_t k = 0; k < m; ++k) {
    rays[k] = {nodes[k].point, nodes[k].direction};
    fixed[k] = options.fix_vertices && nodes[k].vertex != npos;
  }
  const SmoothProjection s = smooth_projection_closed(rays, std::vector<double>(m, 0.0), options.gamma, fixed);
  for (std::size_t k = 0; k < m; ++k) {
    nodes[k].point = s.points[k];
    offsets[k] = s.t[k];
  }
  nodes[m].point = nodes[0].point;
  offsets[m] = offsets[0];
  return offsets;
}

// A closed design continued cyclically by `pad` vertices on each side, its first vertex repeated
// in the middle: v[n-pad] .. v[n-1], v[0] .. v[n-1], v[0], v[1] .. v[pad] (indices mod n). The
// interpolant of this sequence is periodic at the loop's seam up to the influence of its far ends,
// which decays geometrically with pad (by about 4x per span for cubics).
std::vector<Vec3d> cyclic_padded(const std::vector<Vec3d>& v, std::size_t pad) {
  const std::size_t n = v.size();
  std::vector<Vec3d> out;
  out.reserve(n + 2 * pad + 1);
  for (std::size_t j = 0; j < n + 2 * pad + 1; ++j) out.push_back(v[(j + n * (pad / n + 1) - pad) % n]);
  return out;
}

// A node ray of the spline modes, its origin rounded to `grid` (a power of two, 1/512 to 1/256 of
// the spacing) and its direction's components to 2^-20 (1e-6: 1 um at 1 m). Moving one vertex moves
// every node of an interpolating spline, by an amount that falls about 4-fold per span; rounded,
// the far nodes' rays are exactly those of the previous draw, so that a redraw (incremental_draw.h)
// projects only the nodes near the move. Both roundings are far below chord_tolerance_spacings.
Ray rounded_node_ray(const Vec3d& origin, const Vec3d& direction, double grid) {
  if (!direction.allFinite()) return {origin, direction};  // a miss all the same
  const auto round = [](const Vec3d& v, double step) {
    return Vec3d(std::nearbyint(v.x() / step) * step, std::nearbyint(v.y() / step) * step,
                 std::nearbyint(v.z() / step) * step);
  };
  return {round(origin, grid), round(direction, std::ldexp(1.0, -20)).normalized()};
}

// Definitions 5 and 6: the design spline's adaptive node set, each node projected.
// The design vertices moved along their own rays to `standoff` in front of their projections
// (a vertex that misses gets the ray parameter interpolated from its neighbours that hit). The
// rays are unchanged; only where on them the spline passes. Returns the design as it is when no
// vertex hits or when moving would make two consecutive vertices coincide.
std::vector<Vec3d> vertices_near_cloud(const ProjectionContext& context, const DesignPolyline& design,
                                       const std::vector<Vec3d>& directions, const DrawOptions& options) {
  const std::size_t n = design.vertices.size();
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) rays[i] = {design.vertices[i], directions[i]};
  const std::vector<ProjectionResult> hits = project_all(context, rays, options.projection);
  std::vector<double> t(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<std::size_t> hit_index;
  for (std::size_t i = 0; i < n; ++i)
    if (hit(hits[i])) {
      t[i] = (hits[i].point - design.vertices[i]).dot(directions[i]);
      hit_index.push_back(i);
    }
  if (hit_index.empty()) return design.vertices;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isnan(t[i])) continue;
    const auto next = std::lower_bound(hit_index.begin(), hit_index.end(), i);
    if (next == hit_index.begin()) t[i] = t[*next];
    else if (next == hit_index.end()) t[i] = t[hit_index.back()];
    else {
      const std::size_t a = *(next - 1), b = *next;
      const double s = static_cast<double>(i - a) / static_cast<double>(b - a);
      t[i] = (1 - s) * t[a] + s * t[b];
    }
  }
  const double standoff = options.standoff_spacings * context.spacing();
  std::vector<Vec3d> moved(n);
  for (std::size_t i = 0; i < n; ++i) {
    moved[i] = design.vertices[i] + (t[i] - standoff) * directions[i];
    if (i > 0 && !((moved[i] - moved[i - 1]).norm() > 1e-6 * context.spacing())) return design.vertices;
  }
  return moved;
}

std::vector<Node> spline_nodes(const ProjectionContext& context, const DesignPolyline& design,
                               const std::vector<Vec3d>& directions, const DrawOptions& options, DrawnCurve& out) {
  const std::vector<Vec3d> open_vertices =
      options.design_near_cloud ? vertices_near_cloud(context, design, directions, options) : design.vertices;
  // Closed: the loop is the middle of a cyclically padded sequence, parameters params[pad] (vertex
  // 0) to params[pad + n] (vertex 0 again); the nodes outside are discarded.
  const std::size_t n = open_vertices.size();
  const std::size_t pad = options.closed ? static_cast<std::size_t>(2 * options.degree + 2) : 0;
  const std::vector<Vec3d> vertices = options.closed ? cyclic_padded(open_vertices, pad) : open_vertices;
  const std::vector<Vec3d> vertex_directions = options.closed ? cyclic_padded(directions, pad) : directions;
  const std::vector<double> params = chord_length_parameters(vertices, kFn);
  const double u_first = params[pad], u_last = params[pad + (options.closed ? n : n - 1)];
  out.design_spline = interpolate_curve(vertices, params, options.degree);
  const bool single = design.directions.size() == 1;
  if (!single) out.design_directions = interpolate_directions(vertex_directions, params, options.degree);

  DiscretiseOptions d;
  d.tolerance = options.chord_tolerance_spacings * context.spacing();
  d.max_segment_length = options.max_segment_spacings * context.spacing();
  d.max_turn_deg = options.max_turn_deg;
  d.max_points = options.max_nodes;
  const CurveDiscretisation disc = discretise(out.design_spline, d, params);
  out.capped = out.capped || disc.capped;

  std::vector<Ray> rays;
  std::vector<std::size_t> vertex;
  rays.reserve(disc.points.size());
  vertex.reserve(disc.points.size());
  const double grid = std::ldexp(1.0, std::ilogb(context.spacing()) - 8);
  std::size_t next_vertex = 0;
  for (std::size_t k = 0; k < disc.points.size(); ++k) {
    const double u = disc.params[k];
    if (u < u_first || u > u_last) continue;  // the padding of a closed loop
    // The vertices' parameters are breakpoints of the discretisation: they appear exactly.
    std::size_t index = npos;
    while (next_vertex < params.size() && params[next_vertex] < u) ++next_vertex;
    if (next_vertex < params.size() && params[next_vertex] == u) index = next_vertex++;
    // Padded indices back to the design's; the closing copy of vertex 0 is no vertex of its own.
    vertex.push_back(index == npos || index - pad >= n ? npos : index - pad);
    const Vec3d dir = single ? directions[0] : evaluate_direction(out.design_directions, u);
    rays.push_back(rounded_node_ray(disc.points[k], dir, grid));  // NaN where the direction vanishes: a miss
  }
  const std::vector<ProjectionResult> results = project_all(context, rays, options.projection);
  NodeChain chain(out.missed);
  for (std::size_t k = 0; k < rays.size(); ++k) chain.add(rays[k], results[k], vertex[k]);
  return std::move(chain.nodes());
}

// The exporters' spline through the final points; consecutive points that coincide (two nodes
// projected onto one cloud point) are skipped, as interpolation needs distinct parameters.
BSplineCurve fit_points(const std::vector<Vec3d>& points, int degree, double spacing) {
  std::vector<Vec3d> distinct;
  distinct.reserve(points.size());
  for (const Vec3d& p : points)
    if (distinct.empty() || (p - distinct.back()).norm() > 1e-9 * spacing) distinct.push_back(p);
  if (distinct.size() < 2) return {};
  try {
    return interpolate_curve(distinct, degree).curve;
  } catch (const Error&) {
    return {};  // only for chords below the rounding of the total length; the polyline stands
  }
}

// A curve with fewer than 2 distinct nodes: nothing to draw, the splines kept for inspection.
DrawnCurve failed_curve(DrawnCurve out, std::size_t vertices) {
  out.status = CurveStatus::failed;
  out.points.clear();
  out.directions.clear();
  out.node_status.clear();
  out.offsets.clear();
  out.gaps.clear();
  out.vertex_nodes.assign(vertices, npos);
  return out;
}

}  // namespace

namespace draw_detail {

DrawnCurve draw_curve_with(const ProjectionContext& context, const DesignPolyline& design, const DrawOptions& options,
                           const RayProjector& projector) {
  struct Restore {
    const RayProjector* previous;
    ~Restore() { active_projector = previous; }
  } restore{active_projector};
  active_projector = &projector;
  return draw_curve(context, design, options);
}

}  // namespace draw_detail

DrawnCurve draw_curve(const ProjectionContext& context, const DesignPolyline& design, const DrawOptions& options) {
  const std::vector<Vec3d> directions = validate_design(design);
  validate_options(options);
  // Every length of the drawing is a multiple of the spacing: a cloud without one (a single point,
  // or one point repeated) has nothing to draw on.
  if (!(context.spacing() > 0))
    throw Error("draw_curve: the cloud has no point spacing (" + std::to_string(context.cloud().size()) +
                " points, all at one place): curves need a sampled surface");

  if (options.closed && design.vertices.size() < 3)
    throw Error(std::string(kFn) + ": a closed design has " + std::to_string(design.vertices.size()) +
                " vertices, needs at least 3");
  if (options.closed && design.vertices.back() == design.vertices.front())
    throw Error(std::string(kFn) + ": design.vertices[" + std::to_string(design.vertices.size() - 1) +
                "] repeats design.vertices[0] (a closed design closes itself: leave the copy out)");

  DrawnCurve out;
  out.mode = options.mode;
  std::vector<Node> nodes;
  switch (options.mode) {
    case DrawMode::explicit_segments:
    case DrawMode::subdivide:
    case DrawMode::smooth: {
      std::vector<Node> anchors = project_vertices(context, design, directions, options.projection, out.missed);
      if (options.closed && anchors.size() >= 2) {  // the closing edge, sampled like the others
        Node back_to_first = anchors.front();
        back_to_first.vertex = npos;
        anchors.push_back(back_to_first);
      }
      nodes = options.mode == DrawMode::explicit_segments
                  ? explicit_nodes(context, anchors, options, out.missed, out.capped)
                  : subdivided_nodes(context, anchors, options, out.missed, out.capped);
      break;
    }
    case DrawMode::spline:
    case DrawMode::smooth_spline: nodes = spline_nodes(context, design, directions, options, out); break;
  }

  out.closed = options.closed;
  if (options.closed && nodes.size() >= 2) {
    // Close the loop on its first node exactly: the spline's end node is the same ray as its
    // first up to rounding; otherwise (modes 2-4 carry the closing edge already) add the copy.
    Node first = nodes.front();
    first.vertex = npos;
    first.gap_before = false;
    if ((nodes.back().point - first.point).norm() < 1e-6 * context.spacing()) nodes.back() = first;
    else if (nodes.back().point != first.point) nodes.push_back(first);
  }
  out.vertex_nodes.assign(design.vertices.size(), npos);
  if (nodes.size() < 2) {
    out.missed += nodes.size();  // a lone node is no curve: it is dropped too
    return failed_curve(std::move(out), design.vertices.size());
  }
  const bool smooth = options.mode == DrawMode::smooth || options.mode == DrawMode::smooth_spline;
  out.offsets = !smooth          ? std::vector<double>(nodes.size(), 0.0)
                : options.closed ? smooth_nodes_closed(nodes, options)
                                 : smooth_nodes(nodes, options);

  out.points.reserve(nodes.size());
  out.directions.reserve(nodes.size());
  out.node_status.reserve(nodes.size());
  std::vector<double> offsets;
  offsets.reserve(nodes.size());
  bool gap = false;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    gap = gap || nodes[k].gap_before;
    // Two rays can end on the same point (both snapped to one cloud point): keep one, so that the
    // polyline has no zero-length segment.
    if (!out.points.empty() && nodes[k].point == out.points.back()) {
      if (nodes[k].vertex != npos) out.vertex_nodes[nodes[k].vertex] = out.points.size() - 1;
      continue;
    }
    if (nodes[k].vertex != npos) out.vertex_nodes[nodes[k].vertex] = out.points.size();
    if (gap && !out.points.empty()) out.gaps.push_back(out.points.size());
    gap = false;
    out.points.push_back(nodes[k].point);
    out.directions.push_back(nodes[k].direction);
    out.node_status.push_back(nodes[k].status);
    offsets.push_back(out.offsets[k]);
  }
  out.offsets = std::move(offsets);
  if (out.points.size() < 2) {
    out = failed_curve(std::move(out), design.vertices.size());
    return out;
  }
  out.status = out.missed == 0 ? CurveStatus::complete : CurveStatus::partial;
  if (options.mode == DrawMode::spline || options.mode == DrawMode::smooth_spline)
    out.spline = fit_points(out.points, options.degree, context.spacing());
  return out;
}

}  // namespace cloudcurves
