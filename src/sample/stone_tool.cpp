#include <cloudcurves/sample/stone_tool.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/random.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "knapping.h"
#include "stone_geometry.h"

namespace cloudcurves::sample {

using detail::cap_point;
using detail::frame;
using detail::inside_ball;
using detail::kDeg;
using detail::profile_max;

// ---------------------------------------------------------------------------------------------
// StoneBlank

double StoneBlank::implicit(const Vec3d& p) const {
  const double X = p.x() / a, Y = p.y() / b, Z = p.z() / c;
  const double den = 1 - taper * X;
  if (den < 0.1) return X * X - 1 + (Y * Y + Z * Z) / 0.01;  // far beyond the tip: outside
  return X * X + (Y * Y + Z * Z) / (den * den) - 1;
}

Vec3d StoneBlank::gradient(const Vec3d& p) const {
  const double X = p.x() / a, Y = p.y() / b, Z = p.z() / c;
  double den = 1 - taper * X;
  if (den < 0.1) return Vec3d(2 * X / a, 2 * Y / (0.01 * b), 2 * Z / (0.01 * c));
  const double d2 = den * den;
  return Vec3d((2 * X + 2 * taper * (Y * Y + Z * Z) / (d2 * den)) / a, 2 * Y / (d2 * b), 2 * Z / (d2 * c));
}

Vec3d StoneBlank::normal(const Vec3d& p) const { return gradient(p).normalized(); }

double StoneBlank::distance(const Vec3d& p) const { return implicit(p) / gradient(p).norm(); }

Vec3d StoneBlank::point(const Vec3d& s) const {
  const double f = 1 - taper * s.x();
  return {a * s.x(), b * s.y() * f, c * s.z() * f};
}

double StoneBlank::area_element(const Vec3d& s) const {
  // |(J e1) x (J e2)| = |cof(J) s| for the Jacobian J of point() extended to R^3.
  Eigen::Matrix3d J;
  const double f = 1 - taper * s.x();
  J << a, 0, 0, -b * taper * s.y(), b * f, 0, -c * taper * s.z(), 0, c * f;
  const Eigen::Matrix3d cof = J.determinant() * J.inverse().transpose();
  return (cof * s).norm();
}

double StoneBlank::face_height(double x, double y) const {
  const double X = x / a, Y = y / b, den = 1 - taper * X;
  if (std::abs(X) > 1 || den <= 0) return -1;
  const double z2 = den * den * (1 - X * X) - Y * Y;
  return z2 < 0 ? -1 : c * std::sqrt(z2);
}

// ---------------------------------------------------------------------------------------------
// StoneTool

bool StoneTool::inside(const Vec3d& p) const {
  if (!(blank.implicit(p) < 0)) return false;
  for (const StoneScar& s : scars)
    if (!((p - s.centre).squaredNorm() > s.radius * s.radius)) return false;
  return true;
}

double StoneTool::implicit(const Vec3d& p) const {
  double f = blank.distance(p);
  for (const StoneScar& s : scars) f = std::max(f, s.radius - (p - s.centre).norm());
  return f;
}

double StoneTool::residual(int primitive, const Vec3d& p) const {
  if (primitive == kBlank) return blank.distance(p);
  const StoneScar& s = scars.at(static_cast<std::size_t>(primitive));
  return (p - s.centre).norm() - s.radius;
}

int StoneTool::primitive_at(const Vec3d& p) const {
  int best = kBlank;
  double best_r = std::abs(blank.distance(p));
  for (std::size_t i = 0; i < scars.size(); ++i) {
    const double r = std::abs((p - scars[i].centre).norm() - scars[i].radius);
    if (r < best_r) best_r = r, best = static_cast<int>(i);
  }
  return best;
}

Vec3d StoneTool::normal_on(int primitive, const Vec3d& p) const {
  if (primitive == kBlank) return blank.normal(p);
  const StoneScar& s = scars.at(static_cast<std::size_t>(primitive));
  return (s.centre - p).normalized();
}

double StoneTool::cortex_area() const {
  const int nt = 360, np = 720;
  double total = 0;
  for (int i = 0; i < nt; ++i) {
    const double t = M_PI * (i + 0.5) / nt;
    for (int j = 0; j < np; ++j) {
      const double ph = 2 * M_PI * (j + 0.5) / np;
      const Vec3d s(std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t));
      const Vec3d p = blank.point(s);
      bool covered = false;
      for (const StoneScar& sc : scars)
        if (inside_ball(sc, p)) {
          covered = true;
          break;
        }
      if (!covered) total += blank.area_element(s) * std::sin(t);
    }
  }
  return total * (M_PI / nt) * (2 * M_PI / np);
}

Box3d StoneTool::blank_box() const {
  const double g = profile_max(blank.taper);
  Box3d box;
  box.min = Vec3d(-blank.a, -blank.b * g, -blank.c * g);
  box.max = -box.min;
  return box;
}

StoneTool make_stone_tool(std::uint64_t seed, int scars_per_face) {
  return detail::knap(detail::KnappingPlan{}, seed, scars_per_face);
}

// ---------------------------------------------------------------------------------------------
// Sampling

namespace {

// A cell of a primitive's parameter domain, (z, angle) with z uniform in [z0, z1] and the angle in
// [p0, p1] (equal-area coordinates on a sphere); `bound` bounds the area element inside it.
struct ProposalCell {
  int primitive;
  double z0, z1, p0, p1, bound;
};

// Is the sphere (c, r) inside a ball other than `own`?
bool covered_by_ball(const StoneTool& tool, const Vec3d& c, double r, int own) {
  for (std::size_t k = 0; k < tool.scars.size(); ++k)
    if (static_cast<int>(k) != own && (c - tool.scars[k].centre).norm() + r < tool.scars[k].radius) return true;
  return false;
}

// Scar cells whose piece of sphere may lie on the final surface. A cell is dropped only when the
// sphere bounding its patch (1.2 x the largest distance from its centre to 9 samples) lies inside
// another ball, or clear of the blank by 1.5 x that radius of first-order distance (which
// underestimates the true distance outside a convex quadric-like body).
std::vector<ProposalCell> scar_cells(const StoneTool& tool, const std::vector<Vec3d>& e1,
                                         const std::vector<Vec3d>& e2) {
  std::vector<ProposalCell> cells;
  const int cz = 16, cp = 64;
  for (std::size_t k = 0; k < tool.scars.size(); ++k) {
    const StoneScar& sc = tool.scars[k];
    auto at = [&](double z, double psi) {
      const double r = std::sqrt(std::max(0.0, 1 - z * z));
      return Vec3d(sc.centre + sc.radius * (z * sc.cap_axis + r * (std::cos(psi) * e1[k] + std::sin(psi) * e2[k])));
    };
    for (int i = 0; i < cz; ++i)
      for (int j = 0; j < cp; ++j) {
        ProposalCell cell{static_cast<int>(k), sc.cap_cos + (1 - sc.cap_cos) * i / cz,
                          sc.cap_cos + (1 - sc.cap_cos) * (i + 1) / cz, 2 * M_PI * j / cp, 2 * M_PI * (j + 1) / cp,
                          sc.radius * sc.radius};
        const Vec3d centre = at(0.5 * (cell.z0 + cell.z1), 0.5 * (cell.p0 + cell.p1));
        double r = 0;
        for (int a = 0; a <= 2; ++a)
          for (int b = 0; b <= 2; ++b)
            r = std::max(r, (at(cell.z0 + 0.5 * a * (cell.z1 - cell.z0), cell.p0 + 0.5 * b * (cell.p1 - cell.p0)) - centre).norm());
        r = 1.2 * r + 1e-9;
        if (covered_by_ball(tool, centre, r, static_cast<int>(k))) continue;
        if (tool.blank.implicit(centre) > 0 && tool.blank.distance(centre) > 1.5 * r) continue;
        cells.push_back(cell);
      }
  }
  return cells;
}

}  // namespace

namespace {

Cloud sample_stone(const StoneTool& tool, const SampleOptions& options, const char* fn, std::vector<Vec3d>* exact) {
  validate(options, fn);
  const std::size_t ns = tool.scars.size();
  std::vector<Vec3d> e1(ns), e2(ns);
  std::vector<std::vector<std::size_t>> near(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    frame(tool.scars[i].cap_axis, e1[i], e2[i]);
    for (std::size_t j = 0; j < ns; ++j)
      if (j != i && (tool.scars[i].centre - tool.scars[j].centre).norm() < tool.scars[i].radius + tool.scars[j].radius)
        near[i].push_back(j);
  }
  // The blank by direction cells, dropping cells whose patch lies inside a ball; scars by cap cells.
  const DirectionProposal blank(
      [&tool](const Vec3d& d) { return tool.blank.area_element(d); }, 64, 128, 1.1,
      [&tool](const Vec3d* dirs) {
        const Vec3d centre = tool.blank.point(dirs[8]);
        double r = 0;
        for (int k = 0; k < 8; ++k) r = std::max(r, (tool.blank.point(dirs[k]) - centre).norm());
        return !covered_by_ball(tool, centre, 1.2 * r + 1e-9, StoneTool::kBlank);
      });
  const std::vector<ProposalCell> cells = scar_cells(tool, e1, e2);
  std::vector<double> cumulative(cells.size());
  double total = blank.total();
  for (std::size_t c = 0; c < cells.size(); ++c) {
    total += cells[c].bound * (cells[c].z1 - cells[c].z0) * (cells[c].p1 - cells[c].p0);
    cumulative[c] = total;
  }
  if (!(total > 0)) throw Error("sample_stone_tool: the tool has no surface left to sample");
  return sample_surface(
      options, fn,
      [&](Rng& rng) {
        for (;;) {
          const double pick = rng.uniform() * total;
          SurfaceSample out;
          if (pick < blank.total()) {
            double bound = 0;
            const Vec3d s = blank.propose(rng, bound);
            if (rng.uniform() * bound >= tool.blank.area_element(s)) continue;
            const Vec3d p = tool.blank.point(s);
            bool covered = false;
            for (const StoneScar& sc : tool.scars)
              if (inside_ball(sc, p)) {
                covered = true;
                break;
              }
            if (covered) continue;
            out.point = p;
            out.normal = tool.blank.normal(p);
            out.primitive = StoneTool::kBlank;
            return out;
          }
          const std::size_t ci = std::min(
              cells.size() - 1,
              static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()));
          const ProposalCell& cell = cells[ci];
          const double z = rng.uniform(cell.z0, cell.z1), angle = rng.uniform(cell.p0, cell.p1);
          const std::size_t i = static_cast<std::size_t>(cell.primitive);
          const StoneScar& sc = tool.scars[i];
          const Vec3d x = cap_point(sc, e1[i], e2[i], z, angle);
          if (!(tool.blank.implicit(x) < 0)) continue;
          bool covered = false;
          for (std::size_t j : near[i])
            if (inside_ball(tool.scars[j], x)) {
              covered = true;
              break;
            }
          if (covered) continue;
          out.point = x;
          out.normal = (sc.centre - x) / sc.radius;
          out.primitive = static_cast<int>(i);
          return out;
        }
      },
      "primitive", exact);
}

}  // namespace

Cloud sample_stone_tool(const StoneTool& tool, const SampleOptions& options) {
  return sample_stone(tool, options, "sample_stone_tool", nullptr);
}

StoneSamples sample_stone_tool_with_exact(const StoneTool& tool, const SampleOptions& options) {
  StoneSamples out;
  out.cloud = sample_stone(tool, options, "sample_stone_tool_with_exact", &out.exact);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Ridges

double StoneRidge::length() const {
  double l = 0;
  for (std::size_t k = 1; k < points.size(); ++k) l += (points[k] - points[k - 1]).norm();
  return l;
}

namespace {

// Newton projection onto the curve where scar `i`'s sphere meets the blank's surface.
bool project_rim(const StoneTool& tool, const StoneScar& s, Vec3d& x) {
  for (int iter = 0; iter < 60; ++iter) {
    const Vec3d w = x - s.centre;
    const double len = w.norm();
    Eigen::Matrix<double, 2, 3> J;
    J.row(0) = (w / len).transpose();
    J.row(1) = tool.blank.gradient(x).transpose();
    const Eigen::Vector2d F(len - s.radius, tool.blank.implicit(x));
    const Eigen::Matrix2d JJ = J * J.transpose();
    if (std::abs(JJ.determinant()) < 1e-300) return false;
    const Vec3d step = J.transpose() * JJ.ldlt().solve(F);
    x -= step;
    if (step.norm() < 1e-14 * (1 + s.radius)) break;
  }
  const double r1 = std::abs((x - s.centre).norm() - s.radius);
  const double r2 = std::abs(tool.blank.distance(x));
  return r1 < 1e-10 && r2 < 1e-10;
}

bool outside_others(const StoneTool& tool, const Vec3d& x, int a, int b) {
  for (std::size_t k = 0; k < tool.scars.size(); ++k) {
    if (static_cast<int>(k) == a || static_cast<int>(k) == b) continue;
    if (inside_ball(tool.scars[k], x)) return false;
  }
  return true;
}

// Closed loops (as (theta, psi) polylines) of the zero set of values on a periodic grid,
// rows 0..nt (theta), columns 0..np-1 (psi, periodic): marching squares.
std::vector<std::vector<Eigen::Vector2d>> contour_loops(const std::vector<double>& val, int nt, int np, double dt,
                                                        double dp) {
  auto at = [&](int i, int j) { return val[static_cast<std::size_t>(i) * np + ((j % np + np) % np)]; };
  auto hid = [&](int i, int j) { return (static_cast<long>(i) * np + ((j % np + np) % np)) * 2; };
  auto vid = [&](int i, int j) { return (static_cast<long>(i) * np + ((j % np + np) % np)) * 2 + 1; };
  auto crossing = [&](long id) -> Eigen::Vector2d {
    const long node = id / 2;
    const int i = static_cast<int>(node / np), j = static_cast<int>(node % np);
    const double v0 = at(i, j);
    if (id % 2 == 0) {
      const double v1 = at(i, j + 1), t = v0 / (v0 - v1);
      return {i * dt, (j + t) * dp};
    }
    const double v1 = at(i + 1, j), t = v0 / (v0 - v1);
    return {(i + t) * dt, j * dp};
  };
  std::map<long, std::vector<long>> adj;
  auto link = [&](long a, long b) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  };
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double c[4] = {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)};
      int code = 0;
      for (int k = 0; k < 4; ++k)
        if (c[k] < 0) code |= 1 << k;
      if (code == 0 || code == 15) continue;
      const long e[4] = {hid(i, j), vid(i, j + 1), hid(i + 1, j), vid(i, j)};
      // Edge k joins corners k and k+1 (e0: c0-c1, e1: c1-c2, e2: c3-c2, e3: c0-c3).
      const bool cut[4] = {(c[0] < 0) != (c[1] < 0), (c[1] < 0) != (c[2] < 0), (c[3] < 0) != (c[2] < 0),
                           (c[0] < 0) != (c[3] < 0)};
      if (code == 5 || code == 10) {
        const bool centre_in = (c[0] + c[1] + c[2] + c[3]) < 0;
        const bool join02 = (code == 5) == centre_in;  // the inside corners 0 and 2 are connected
        if (join02) link(e[0], e[1]), link(e[2], e[3]);
        else link(e[0], e[3]), link(e[1], e[2]);
        continue;
      }
      long ends[2];
      int n = 0;
      for (int k = 0; k < 4; ++k)
        if (cut[k] && n < 2) ends[n++] = e[k];
      if (n == 2) link(ends[0], ends[1]);
    }
  std::vector<std::vector<Eigen::Vector2d>> loops;
  std::map<long, bool> used;
  for (const auto& [start, nb] : adj) {
    if (used[start]) continue;
    std::vector<Eigen::Vector2d> loop;
    long prev = -1, cur = start;
    while (cur >= 0 && !used[cur]) {
      used[cur] = true;
      loop.push_back(crossing(cur));
      long next = -1;
      for (long cand : adj[cur])
        if (cand != prev && !used[cand]) {
          next = cand;
          break;
        }
      prev = cur;
      cur = next;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

// Points at arc-length spacing <= h along a polyline (closed: the first point is not repeated).
std::vector<Vec3d> resample(const std::vector<Vec3d>& pts, bool closed, double h) {
  std::vector<Vec3d> p = pts;
  if (closed) p.push_back(pts.front());
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
  const double total = s.back();
  const int count = std::max(closed ? 8 : 1, static_cast<int>(std::ceil(total / h)));
  std::vector<Vec3d> out;
  std::size_t seg = 0;
  const int last = closed ? count - 1 : count;
  for (int k = 0; k <= last; ++k) {
    const double target = total * k / count;
    while (seg + 2 < p.size() && s[seg + 1] < target) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double f = len > 0 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(p[seg] + f * (p[seg + 1] - p[seg]));
  }
  return out;
}

struct RidgeBuilder {
  const StoneTool& tool;
  double step;
  std::vector<StoneRidge> out;

  void emit(std::vector<Vec3d> pts, int a, int b, bool closed) {
    if (pts.size() < 2) return;
    if (closed) pts.push_back(pts.front());
    StoneRidge r;
    r.primitive_a = std::min(a, b);
    r.primitive_b = std::max(a, b);
    r.closed = closed;
    r.outline = r.primitive_a >= 0 && tool.scars[static_cast<std::size_t>(r.primitive_a)].face !=
                                          tool.scars[static_cast<std::size_t>(r.primitive_b)].face;
    for (const Vec3d& x : pts) {
      const double c = std::clamp(tool.normal_on(a, x).dot(tool.normal_on(b, x)), -1.0, 1.0);
      r.dihedral_deg.push_back(std::acos(c) / kDeg);
    }
    r.points = std::move(pts);
    if (r.length() > 1e-6) out.push_back(std::move(r));
  }

  // Splits a closed sequence of curve points by `on`, refining each transition with `bisect`.
  // `pts` are spaced finely; each run is resampled at `step` with `refine` applied to new points.
  template <class On, class Bisect, class Resample>
  void runs(const std::vector<Vec3d>& pts, int a, int b, On on, Bisect bisect, Resample resample_run) {
    const std::size_t n = pts.size();
    std::vector<char> flag(n);
    std::size_t count_on = 0;
    for (std::size_t k = 0; k < n; ++k) count_on += (flag[k] = on(pts[k]) ? 1 : 0);
    if (count_on == 0) return;
    if (count_on == n) {
      emit(resample_run(pts, true), a, b, true);
      return;
    }
    std::size_t start = 0;
    while (flag[start]) ++start;  // an off point: runs begin after it
    std::vector<Vec3d> run;
    for (std::size_t m = 1; m <= n; ++m) {
      const std::size_t k = (start + m) % n, prev = (start + m - 1) % n;
      if (flag[k] && !flag[prev]) {
        run.clear();
        run.push_back(bisect(pts[prev], pts[k]));  // exact start
        run.push_back(pts[k]);
      } else if (flag[k]) {
        run.push_back(pts[k]);
      } else if (!flag[k] && flag[prev]) {
        run.push_back(bisect(pts[k], pts[prev]));  // exact end (bisect(off, on))
        emit(resample_run(run, false), a, b, false);
        run.clear();
      }
    }
  }
};

}  // namespace

std::vector<StoneRidge> stone_ridges(const StoneTool& tool, double step) {
  if (!(step > 0) || !std::isfinite(step)) {
    std::ostringstream msg;
    msg << "stone_ridges: step=" << step << " must be positive and finite";
    throw Error(msg.str());
  }
  RidgeBuilder rb{tool, step, {}};
  const double fine = std::min(step, 0.25);
  const std::size_t ns = tool.scars.size();

  // Scar rims on the blank.
  for (std::size_t i = 0; i < ns; ++i) {
    const StoneScar& s = tool.scars[i];
    const int ii = static_cast<int>(i);
    Vec3d e1, e2;
    frame(s.cap_axis, e1, e2);
    const double cap = std::acos(std::clamp(s.cap_cos, -1.0, 1.0));
    const double dang = std::min(0.5 / s.radius, cap / 16);
    const int nt = std::max(8, static_cast<int>(std::ceil(cap / dang)));
    const int np = std::max(64, static_cast<int>(std::ceil(2 * M_PI / dang)));
    const double dt = cap / nt, dp = 2 * M_PI / np;
    auto sphere_point = [&](double t, double p) {
      return Vec3d(s.centre + s.radius * (std::cos(t) * s.cap_axis + std::sin(t) * (std::cos(p) * e1 + std::sin(p) * e2)));
    };
    std::vector<double> val(static_cast<std::size_t>(nt + 1) * np);
    for (int a = 0; a <= nt; ++a)
      for (int b = 0; b < np; ++b) val[static_cast<std::size_t>(a) * np + b] = tool.blank.distance(sphere_point(a * dt, b * dp));
    for (const auto& loop : contour_loops(val, nt, np, dt, dp)) {
      std::vector<Vec3d> pts;
      for (const Eigen::Vector2d& tp : loop) {
        Vec3d x = sphere_point(tp.x(), tp.y());
        if (project_rim(tool, s, x)) pts.push_back(x);
      }
      if (pts.size() < 3) continue;
      std::vector<Vec3d> dense;
      for (Vec3d x : resample(pts, true, fine))
        if (project_rim(tool, s, x)) dense.push_back(x);
      if (dense.size() < 3) continue;
      auto on = [&](const Vec3d& x) { return outside_others(tool, x, ii, ii); };
      auto bisect = [&](Vec3d off, Vec3d in) {
        for (int it = 0; it < 80 && (off - in).norm() > 1e-12; ++it) {
          Vec3d mid = 0.5 * (off + in);
          if (!project_rim(tool, s, mid)) break;
          (on(mid) ? in : off) = mid;
        }
        return in;
      };
      auto resample_run = [&](const std::vector<Vec3d>& run, bool closed) {
        std::vector<Vec3d> r = resample(run, closed, step);
        std::vector<Vec3d> ok;
        for (std::size_t k = 0; k < r.size(); ++k) {
          const bool endpoint = !closed && (k == 0 || k + 1 == r.size());
          Vec3d x = endpoint ? (k == 0 ? run.front() : run.back()) : r[k];
          if (!endpoint && !project_rim(tool, s, x)) continue;
          ok.push_back(x);
        }
        return ok;
      };
      rb.runs(dense, StoneTool::kBlank, ii, on, bisect, resample_run);
    }
  }

  // Circle arcs between two scars, inside the blank.
  for (std::size_t i = 0; i < ns; ++i)
    for (std::size_t j = i + 1; j < ns; ++j) {
      const StoneScar &si = tool.scars[i], &sj = tool.scars[j];
      const Vec3d d = sj.centre - si.centre;
      const double dist = d.norm();
      if (dist >= si.radius + sj.radius || dist <= std::abs(si.radius - sj.radius)) continue;
      const Vec3d e = d / dist;
      const double along = (dist * dist + si.radius * si.radius - sj.radius * sj.radius) / (2 * dist);
      const double rho = std::sqrt(std::max(0.0, si.radius * si.radius - along * along));
      const Vec3d o = si.centre + along * e;
      Vec3d u1, u2;
      frame(e, u1, u2);
      auto at = [&](double alpha) { return Vec3d(o + rho * (std::cos(alpha) * u1 + std::sin(alpha) * u2)); };
      const int ii = static_cast<int>(i), jj = static_cast<int>(j);
      auto on = [&](const Vec3d& x) { return tool.blank.implicit(x) < 0 && outside_others(tool, x, ii, jj); };
      // Work in the angle: points carry their angle in a side table keyed by index.
      const int m = std::max(64, static_cast<int>(std::ceil(2 * M_PI * rho / fine)));
      std::vector<char> flag(static_cast<std::size_t>(m));
      int count_on = 0;
      for (int k = 0; k < m; ++k) count_on += (flag[static_cast<std::size_t>(k)] = on(at(2 * M_PI * k / m)) ? 1 : 0);
      if (count_on == 0) continue;
      auto arc = [&](double a0, double a1, bool closed) {
        const int count = std::max(closed ? 8 : 1, static_cast<int>(std::ceil(rho * (a1 - a0) / step)));
        std::vector<Vec3d> pts;
        const int last = closed ? count - 1 : count;
        for (int k = 0; k <= last; ++k) pts.push_back(at(a0 + (a1 - a0) * k / count));
        rb.emit(std::move(pts), ii, jj, closed);
      };
      if (count_on == m) {
        arc(0, 2 * M_PI, true);
        continue;
      }
      auto bisect = [&](double off, double in) {
        for (int it = 0; it < 80 && std::abs(off - in) > 1e-15; ++it) {
          const double mid = 0.5 * (off + in);
          (on(at(mid)) ? in : off) = mid;
        }
        return in;
      };
      int start = 0;
      while (flag[static_cast<std::size_t>(start)]) ++start;
      double run_start = 0;
      for (int q = 1; q <= m; ++q) {
        const int k = start + q, prev = k - 1;  // unwrapped indices
        const bool fk = flag[static_cast<std::size_t>(k % m)], fp = flag[static_cast<std::size_t>(prev % m)];
        const double ak = 2 * M_PI * k / m, ap = 2 * M_PI * prev / m;
        if (fk && !fp) run_start = bisect(ap, ak);
        if (!fk && fp) arc(run_start, bisect(ak, ap), false);
      }
    }
  return rb.out;
}

std::vector<std::vector<Vec3d>> ridge_curves(const StoneTool& tool, double step) {
  std::vector<std::vector<Vec3d>> out;
  for (StoneRidge& r : stone_ridges(tool, step)) out.push_back(std::move(r.points));
  return out;
}

}  // namespace cloudcurves::sample
