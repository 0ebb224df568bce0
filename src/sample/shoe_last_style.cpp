// The designer's style lines on the sample last, from its sections: exact surface points found
// along rays from inside (ShoeLast::exit_point) or, for the featherline, on the blend's diagonal.
#include <cloudcurves/sample/shoe_last_style.h>

#include <cloudcurves/core/error.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves::sample {
namespace {

Vec3d on_surface(const ShoeLast& last, const Vec3d& inside, const Vec3d& direction, const char* line) {
  const auto p = last.exit_point(inside, direction);
  if (!p) throw Error(std::string("shoe_last_style_lines: the ") + line + " ray starts outside the last");
  return *p;
}

// The surface point of the section at x reached from its core at angle alpha from straight up,
// towards the lateral side for alpha < 0.
Vec3d section_point(const ShoeLast& last, double x, double alpha, const char* line) {
  const LastSection s = last.section(x);
  const double m = last.medial_sign();
  const Vec3d core(x, s.centre_y, s.core);
  return on_surface(last, core, Vec3d(0, m * std::sin(alpha), std::cos(alpha)), line);
}

// Where the featherline crosses the vertical half-plane from (x0, y0) at plan angle phi: first
// the middle of the bottom/side blend (the height z(x) at which the bottom blend is 2^(-1/p), and
// there the point where the field is zero), then, across the edge in that half-plane, the point
// where the exact normal turns fastest (the blend's middle is off it where the bottom's and the
// side's scales differ).
Vec3d feather_point(const ShoeLast& last, double x0, double y0, double phi) {
  const double k = std::pow(2.0, -1.0 / last.shape().feather_sharpness);
  auto at = [&](double rho) {
    const double x = x0 + rho * std::cos(phi), y = y0 + rho * std::sin(phi);
    const LastSection s = last.section(x);
    return Vec3d(x, y, s.core - k * (s.core - s.bottom));
  };
  double lo = 0, hi = 0;
  for (;;) {
    hi = lo + 1.0;
    if (last.field(at(hi)) >= 0) break;
    lo = hi;
    if (lo > 2 * last.shape().length) throw Error("shoe_last_style_lines: the featherline search left the last");
  }
  while (hi - lo > 1e-10) {
    const double mid = 0.5 * (lo + hi);
    (last.field(at(mid)) < 0 ? lo : hi) = mid;
  }
  const Vec3d middle = at(0.5 * (lo + hi));
  // Rays from 6 mm inside, in the plane of the plan direction and z, 1/4 degree apart.
  const Vec3d out(std::cos(phi), std::sin(phi), 0), up = Vec3d::UnitZ();
  Vec3d n = last.normal_at(middle);
  Vec3d u = (n.dot(out) * out + n.dot(up) * up).normalized();
  const Vec3d w = out.cross(up).cross(u).normalized();  // in the plane, across u
  const Vec3d inside = middle - 6 * u;
  auto surface = [&](double beta) { return *last.exit_point(inside, std::cos(beta) * u + std::sin(beta) * w); };
  const double step = 0.25 * M_PI / 180;
  const int m = 240;  // +-60 degrees
  double best = -1, best_beta = 0;
  for (int i = -m; i <= m; ++i) {
    const double beta = i * step;
    const Vec3d a = surface(beta - step), b = surface(beta + step);
    const double turn = std::acos(std::clamp(last.normal_at(a).dot(last.normal_at(b)), -1.0, 1.0));
    const double kappa = turn / (b - a).norm();
    if (kappa > best) best = kappa, best_beta = beta;
  }
  return surface(best_beta);
}

StyleLine make_line(const ShoeLast& last, std::string name, std::vector<Vec3d> points, bool closed) {
  StyleLine line;
  line.name = std::move(name);
  for (const Vec3d& p : points) line.normals.push_back(last.normal_at(p));
  line.points = std::move(points);
  line.closed = closed;
  return line;
}

}  // namespace

std::vector<StyleLine> shoe_last_style_lines(const ShoeLast& last) {
  const ShoeLastShape& a = last.shape();
  const double L = a.length, xh = a.heel_back, m = last.medial_sign();
  const double seat = a.ground + a.heel_height;
  std::vector<StyleLine> lines;

  // Topline: horizontal rays from the cone's axis; phi = 0 at the back, pi/2 lateral, pi the throat.
  const double xa = xh + 0.25 * L;
  const double z_back = seat + 60, z_lateral = seat + 42, z_medial = seat + 46;
  const double z_throat = a.ground + a.instep_height - 6;
  std::vector<Vec3d> topline;
  const int nt = 32;
  for (int i = 0; i < nt; ++i) {
    const double phi = 2 * M_PI * i / nt, c = std::cos(phi), s = std::sin(phi);
    const double side = s > 0 ? z_lateral : z_medial;
    const double z = side + (z_back - side) * std::pow(std::max(0.0, c), 2) +
                     (z_throat - side) * std::pow(std::max(0.0, -c), 2);
    const LastSection sec = last.section(xa);
    topline.push_back(on_surface(last, Vec3d(xa, sec.centre_y, z), Vec3d(-c, -m * s, 0), "topline"));
  }
  lines.push_back(make_line(last, "topline", topline, true));

  // Vamp line: over the instep ahead of the throat, sweeping back down the sides.
  const double x_vamp = xh + 0.54 * L + 22;
  std::vector<Vec3d> vamp;
  const double reach = 105 * M_PI / 180;
  for (int i = 0; i <= 14; ++i) {
    const double alpha = -reach + 2 * reach * i / 14, t = alpha / reach;
    vamp.push_back(section_point(last, x_vamp - 30 * t * t, alpha, "vamp"));
  }
  lines.push_back(make_line(last, "vamp", vamp, false));

  // Featherline first (the quarter lines end on it): plan rays from the middle of the length.
  const double x0 = xh + 0.5 * L, y0 = last.section(x0).centre_y;
  std::vector<Vec3d> feather;
  const int nf = 48;
  for (int i = 0; i < nf; ++i) feather.push_back(feather_point(last, x0, y0, M_PI - m * 2 * M_PI * i / nf));

  // Quarter lines: from the topline's front third down and back to the featherline at the waist,
  // each ray from its section's core, the last one through the featherline's point there.
  for (const double sense : {-1.0, 1.0}) {  // lateral, medial
    const Vec3d start = topline[sense < 0 ? 12 : 20];
    const double x_target = xh + 0.33 * L;
    Vec3d end = feather.front();
    for (const Vec3d& f : feather)
      if (sense * m * (f.y() - y0) > 0 && std::abs(f.x() - x_target) < std::abs(end.x() - x_target)) end = f;
    const LastSection s0 = last.section(start.x()), s1 = last.section(end.x());
    const double a0 = std::atan2(m * (start.y() - s0.centre_y), start.z() - s0.core);
    const double a1 = std::atan2(m * (end.y() - s1.centre_y), end.z() - s1.core);
    std::vector<Vec3d> quarter{start};
    for (int i = 1; i < 8; ++i) {
      const double t = i / 8.0;
      const double x = start.x() + (end.x() - start.x()) * t - 8 * std::sin(M_PI * t);
      quarter.push_back(section_point(last, x, a0 + (a1 - a0) * t, "quarter"));
    }
    quarter.push_back(end);
    lines.push_back(make_line(last, sense < 0 ? "quarter_lateral" : "quarter_medial", quarter, false));
  }
  lines.push_back(make_line(last, "featherline", feather, true));
  return lines;
}

std::vector<StyleDesign> shoe_last_style_design(const ShoeLast& last, double standoff) {
  if (!(standoff > 0) || !std::isfinite(standoff))
    throw Error("shoe_last_style_design: standoff=" + std::to_string(standoff) + " must be positive");
  std::vector<StyleDesign> design;
  for (const StyleLine& line : shoe_last_style_lines(last)) {
    StyleDesign d;
    d.id = line.name;
    for (std::size_t i = 0; i < line.points.size(); ++i) {
      d.polyline.vertices.push_back(line.points[i] + standoff * line.normals[i]);
      d.polyline.directions.push_back(-line.normals[i]);
    }
    if (line.closed) {
      d.polyline.vertices.push_back(d.polyline.vertices.front());
      d.polyline.directions.push_back(d.polyline.directions.front());
    }
    design.push_back(std::move(d));
  }
  return design;
}

}  // namespace cloudcurves::sample
