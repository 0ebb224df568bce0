// draw_illustration: the views laid out side by side to scale, their outlines and visible line
// runs as SVG paths, the scale bar; the analysis style's shading as embedded PNGs.
#include <cloudcurves/export/illustration.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

#include "export/illustration_internal.h"
#include "export/svg_support.h"
#include "io/atomic_file.h"

namespace cloudcurves {

using export_detail::fixed;
using export_detail::xml_escape;
using illustration_detail::Vec2d;

namespace {

constexpr double kMaxPageMm = 1e9;  // 1000 km: no drawing is meant beyond; 0.01 mm steps stay exact

void check(bool ok, const char* function, const char* name, double value, const char* rule) {
  if (!ok) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", value);
    throw Error(std::string(function) + ": " + name + "=" + buf + " " + rule);
  }
}

enum class Stroke { sharp_ridge, ridge, sharp_valley, valley };

struct ViewDrawing {
  illustration_detail::ViewRaster raster;
  std::vector<illustration_detail::Loop> loops;
  // Per input line: its visible runs in view coordinates.
  std::vector<std::vector<std::vector<Vec2d>>> runs;
  Vec2d lo = Vec2d::Zero(), hi = Vec2d::Zero();  // extent drawn (cloud units)
  double left_mm = 0;                             // page position of lo.x
};

// Where the drawing's numbers go on the page: x right, y down, print millimetres.
struct Placement {
  double left_mm = 0, top_mm = 0, scale = 1, lo_x = 0, hi_y = 0;
  double x(double vx) const { return left_mm + (vx - lo_x) * scale; }
  double y(double vy) const { return top_mm + (hi_y - vy) * scale; }
};

void append_polyline(std::string& d, const std::vector<Vec2d>& pts, const Placement& at, bool close) {
  for (std::size_t k = 0; k < pts.size(); ++k) {
    d += k == 0 ? 'M' : 'L';
    d += fixed(at.x(pts[k].x()));
    d += ' ';
    d += fixed(at.y(pts[k].y()));
  }
  if (close) d += 'Z';
}

std::string svg_number_mm(double v) { return fixed(v) + "mm"; }

}  // namespace

void validate(const IllustrationOptions& o, const char* f) {
  if (o.views.empty()) throw Error(std::string(f) + ": views is empty (give front, back, left or right)");
  std::set<std::string> seen;
  for (const std::string& v : o.views) {
    if (v != "front" && v != "back" && v != "left" && v != "right")
      throw Error(std::string(f) + ": unknown view '" + v + "' (expected front, back, left or right)");
    if (!seen.insert(v).second) throw Error(std::string(f) + ": view '" + v + "' is listed twice");
  }
  auto positive = [&](const char* name, double v) { check(std::isfinite(v) && v > 0, f, name, v, "must be positive and finite"); };
  auto non_negative = [&](const char* name, double v) {
    check(std::isfinite(v) && v >= 0, f, name, v, "must be zero or positive and finite");
  };
  positive("scale", o.scale);
  positive("thick_mm", o.thick_mm);
  positive("thin_mm", o.thin_mm);
  positive("font_mm", o.font_mm);
  positive("cell_spacings", o.cell_spacings);
  non_negative("valley_dash_mm", o.valley_dash_mm);
  non_negative("rim_merge_mm", o.rim_merge_mm);
  non_negative("min_run_mm", o.min_run_mm);
  non_negative("margin_mm", o.margin_mm);
  non_negative("gap_mm", o.gap_mm);
  non_negative("spacing", o.spacing);
  non_negative("closing_spacings", o.closing_spacings);
  non_negative("depth_tolerance_spacings", o.depth_tolerance_spacings);
  non_negative("outline_smoothing_spacings", o.outline_smoothing_spacings);
  check(o.min_loop_fraction >= 0 && o.min_loop_fraction < 1, f, "min_loop_fraction", o.min_loop_fraction,
        "must be in [0, 1)");
  check(o.max_raster_points >= 1, f, "max_raster_points", static_cast<double>(o.max_raster_points), "must be at least 1");
}

double automatic_scale(double length, const std::string& unit) {
  check(std::isfinite(length) && length > 0, "automatic_scale", "length", length, "must be positive and finite");
  if (unit == "mm" && length >= 20 && length <= 400) return 1;
  // The largest 1-2-5 value with length x scale <= 250 mm (then at least 100 mm).
  const double target = 250 / length;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  for (double step : {5.0, 2.0, 1.0})
    if (step * decade <= target * (1 + 1e-12)) return step * decade;
  return decade;
}

double scale_bar_length(double length) {
  check(std::isfinite(length) && length > 0, "scale_bar_length", "length", length, "must be positive and finite");
  const double target = 0.3 * length;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  double best = decade, best_error = 1e300;
  for (double d : {decade / 10, decade, decade * 10})
    for (double m : {1.0, 2.0, 5.0}) {
      const double error = std::abs(std::log(m * d / target));
      if (error < best_error - 1e-12) {
        best_error = error;
        best = m * d;
      }
    }
  return best;
}

Illustration draw_illustration(const Cloud& cloud, const std::vector<FeatureLine>& lines,
                               const IllustrationOptions& o) {
  using namespace illustration_detail;
  const auto start = std::chrono::steady_clock::now();
  const char* fn = "draw_illustration";
  validate(o, fn);
  cloud.validate();
  if (cloud.empty()) throw Error("draw_illustration: the cloud is empty");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite()) throw Error("draw_illustration: cloud point " + std::to_string(i) + " is not finite");
  const bool analysis = o.style == IllustrationStyle::analysis;

  // The lines in the local frame, closed loops closed.
  std::vector<std::vector<Vec3d>> polylines(lines.size());
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const FeatureLine& line = lines[l];
    auto& pl = polylines[l];
    if (!line.polyline.empty()) {
      pl = line.polyline;
    } else {
      for (std::uint32_t idx : line.points) {
        if (idx >= cloud.size())
          throw Error("draw_illustration: line " + std::to_string(l) + " has point index " + std::to_string(idx) +
                      " beyond the cloud's " + std::to_string(cloud.size()) + " points");
        pl.push_back(cloud.points[idx].cast<double>());
      }
    }
    if (line.closed && pl.size() > 2 && pl.front().allFinite() && pl.front() != pl.back()) pl.push_back(pl.front());
  }

  Illustration result;
  IllustrationReport& report = result.report;
  const RasterPoints rp = raster_points(cloud, o.max_raster_points, analysis);
  double spacing = 0;
  if (o.spacing > 0)
    spacing = o.spacing * std::sqrt(static_cast<double>(rp.source_size) / static_cast<double>(rp.points.size()));
  else
    spacing = raster_spacing(rp.points);
  const Frame frame = principal_frame(rp.points, o.align);
  report.right = frame.right;
  report.up = frame.up;
  report.toward = frame.toward;
  report.spacing = spacing;
  report.raster_points = rp.points.size();

  RasterSettings settings;
  settings.spacing = spacing;
  settings.cell = o.cell_spacings * spacing;
  settings.closing_radius = o.closing_spacings * spacing;
  settings.depth_tolerance = o.depth_tolerance_spacings * spacing;
  settings.layer_window = 4.5 * spacing;
  settings.layer_gap = settings.depth_tolerance;
  settings.accumulate_normals = analysis && !rp.normals.empty();
  // A grid far larger than the points can fill (stray points far off) only costs time: at most
  // 64 cells per point (the stone tool at 250k points needs about one), between 250k and 4M.
  settings.max_cells = std::clamp<std::size_t>(64 * rp.points.size(), 250000, 4000000);
  const double rim_merge = analysis ? 0.0 : o.rim_merge_mm / o.scale;
  const double simplify_tolerance = 0.02 / o.scale;  // 0.02 print mm

  std::vector<ViewDrawing> views(o.views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    ViewDrawing& view = views[v];
    view.raster = rasterise(rp, view_axes(frame, o.views[v]), settings);
    view.loops = trace_outline(view.raster.mask, view.raster.grid, o.min_loop_fraction,
                               o.outline_smoothing_spacings * spacing, simplify_tolerance);
    view.runs.resize(lines.size());
    RunSettings runs;
    runs.rim_merge = rim_merge;
    runs.merge_gap = 3 * view.raster.grid.cell;
    runs.min_run = o.min_run_mm / o.scale;
    IllustrationViewReport vr;
    vr.name = o.views[v];
    vr.outline_loops = view.loops.size();
    std::size_t skipped = 0;
    for (std::size_t l = 0; l < lines.size(); ++l) {
      if (lines[l].type == FeatureType::valley && !o.valleys) continue;
      view.runs[l] = visible_runs(view.raster, polylines[l], runs, skipped);
      for (auto& run : view.runs[l]) run = simplify(run, simplify_tolerance / 2, false);
      if (!view.runs[l].empty()) ++vr.lines_drawn;
      vr.runs += view.runs[l].size();
    }
    if (v == 0) report.skipped_points = skipped;
    // The extent drawn: the outline's (stray points dropped with their loops), else the points'.
    bool any = false;
    for (const Loop& loop : view.loops)
      for (const Vec2d& p : loop.points) {
        view.lo = any ? Vec2d(view.lo.cwiseMin(p)) : p;
        view.hi = any ? Vec2d(view.hi.cwiseMax(p)) : p;
        any = true;
      }
    if (!any) {
      view.lo = view.raster.min;
      view.hi = view.raster.max;
    }
    vr.width = view.hi.x() - view.lo.x();
    vr.height = view.hi.y() - view.lo.y();
    report.views.push_back(vr);
  }
  report.cell = views.front().raster.grid.cell;

  // Layout: views left to right with a common vertical axis (they share `up`).
  double top = views.front().hi.y(), bottom = views.front().lo.y(), widest = 0;
  for (const ViewDrawing& view : views) {
    top = std::max(top, view.hi.y());
    bottom = std::min(bottom, view.lo.y());
    widest = std::max(widest, view.hi.x() - view.lo.x());
  }
  double length = top - bottom;
  if (!(length > 0)) length = std::max(widest, report.cell);
  const double s = o.scale;
  double x_mm = o.margin_mm;
  for (std::size_t v = 0; v < views.size(); ++v) {
    views[v].left_mm = x_mm;
    x_mm += (views[v].hi.x() - views[v].lo.x()) * s + (v + 1 < views.size() ? o.gap_mm : 0);
  }
  const double views_top_mm = o.margin_mm;
  double y_mm = views_top_mm + (top - bottom) * s;
  const double label_y_mm = y_mm + 1.6 * o.font_mm;
  if (o.labels) y_mm = label_y_mm + 0.4 * o.font_mm;
  const double bar = scale_bar_length(length);
  report.scale_bar = bar;
  const double bar_mm = bar * s, bar_height_mm = std::max(1.2, 2 * o.thin_mm);
  const double bar_y_mm = y_mm + std::max(4.0, 1.5 * o.font_mm);
  std::string bar_label = fixed(bar, 6) + (o.unit.empty() ? "" : " " + o.unit);
  if (o.scale_bar) y_mm = bar_y_mm + bar_height_mm + 1.6 * o.font_mm;
  double width_mm = x_mm;
  if (o.scale_bar)  // room for the right-hand label
    width_mm = std::max(width_mm, o.margin_mm + bar_mm + 0.35 * o.font_mm * static_cast<double>(bar_label.size()));
  width_mm += o.margin_mm;
  const double height_mm = y_mm + o.margin_mm;
  // A scale typed wrong (1e308) would give an infinite page, written as viewBox="0 0 0 0".
  if (!(width_mm <= kMaxPageMm && height_mm <= kMaxPageMm)) {
    char page[96];
    std::snprintf(page, sizeof page, "%g x %g mm", width_mm, height_mm);
    check(false, "draw_illustration", "scale", o.scale,
          ("makes the page " + std::string(page) + "; a page is at most 1e9 mm (1000 km) a side").c_str());
  }
  report.page_width_mm = width_mm;
  report.page_height_mm = height_mm;

  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\""
      << " xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" version=\"1.1\""
      << " width=\"" << svg_number_mm(width_mm) << "\" height=\"" << svg_number_mm(height_mm) << "\" viewBox=\"0 0 "
      << fixed(width_mm) << ' ' << fixed(height_mm) << "\">\n";
  out << "<title>" << xml_escape(o.title.empty() ? "cloudcurves illustration" : o.title) << "</title>\n";
  auto vec = [](const Vec3d& a) { return fixed(a.x(), 4) + " " + fixed(a.y(), 4) + " " + fixed(a.z(), 4); };
  out << "<desc>cloudcurves illustration, style " << to_string(o.style) << "; scale: 1 cloud unit ("
      << xml_escape(o.unit) << ") = " << fixed(s, 6) << " mm on the page (user unit: 1 mm); front view axes in the cloud's local frame: right "
      << vec(frame.right) << ", up " << vec(frame.up) << ", toward the viewer " << vec(frame.toward)
      << "; point spacing " << fixed(spacing, 6) << "</desc>\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";

  std::vector<Placement> places(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    places[v].left_mm = views[v].left_mm;
    places[v].top_mm = views_top_mm;
    places[v].scale = s;
    places[v].lo_x = views[v].lo.x();
    places[v].hi_y = top;
  }

  if (analysis) {  // all shading first, so no view's image covers a neighbour's lines
    out << "<g id=\"shading\" inkscape:groupmode=\"layer\" inkscape:label=\"shading\">\n";
    for (std::size_t v = 0; v < views.size(); ++v) {
      const Grid& g = views[v].raster.grid;
      const std::string png = encode_png_grey(shade(views[v].raster), g.nx, g.ny);
      const Placement& at = places[v];
      out << "<image x=\"" << fixed(at.x(g.x0 - g.cell / 2)) << "\" y=\"" << fixed(at.y(g.y0 + (g.ny - 0.5) * g.cell))
          << "\" width=\"" << fixed(g.nx * g.cell * s) << "\" height=\"" << fixed(g.ny * g.cell * s)
          << "\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64," << base64(png) << "\"/>\n";
    }
    out << "</g>\n";
  }

  const char* ridge_colour = analysis ? "#d62728" : "#000";  // red as the web page's curvature map
  const char* valley_colour = analysis ? "#1f5fc8" : "#000";
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ViewDrawing& view = views[v];
    const Placement& at = places[v];
    const std::string& name = o.views[v];
    out << "<g id=\"" << name << "\" inkscape:groupmode=\"layer\" inkscape:label=\"" << name
        << "\" fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    // Thin lines under thick ones, the outline on top.
    const Stroke order[4] = {Stroke::valley, Stroke::ridge, Stroke::sharp_valley, Stroke::sharp_ridge};
    for (const Stroke kind : order) {
      const bool sharp = kind == Stroke::sharp_ridge || kind == Stroke::sharp_valley;
      const bool valley = kind == Stroke::valley || kind == Stroke::sharp_valley;
      std::string body;
      for (std::size_t l = 0; l < lines.size(); ++l) {
        if (view.runs[l].empty() || lines[l].sharp != sharp || (lines[l].type == FeatureType::valley) != valley) continue;
        std::string d;
        for (const auto& run : view.runs[l]) append_polyline(d, run, at, false);
        body += "<path id=\"" + name + "-line" + std::to_string(l) + "\" d=\"" + d + "\"/>\n";
      }
      if (body.empty()) continue;
      const char* cls = kind == Stroke::sharp_ridge    ? "ridges sharp"
                        : kind == Stroke::ridge        ? "ridges"
                        : kind == Stroke::sharp_valley ? "valleys sharp"
                                                       : "valleys";
      out << "<g class=\"" << cls << "\" stroke=\"" << (valley ? valley_colour : ridge_colour) << "\" stroke-width=\""
          << fixed(sharp ? o.thick_mm : o.thin_mm, 3) << "\"";
      if (valley && !sharp && o.valley_dash_mm > 0)
        out << " stroke-dasharray=\"" << fixed(o.valley_dash_mm, 3) << ' ' << fixed(o.valley_dash_mm, 3) << "\"";
      out << ">\n" << body << "</g>\n";
    }
    if (!view.loops.empty()) {
      std::string d;
      for (const Loop& loop : view.loops) append_polyline(d, loop.points, at, true);
      out << "<path id=\"" << name << "-outline\" class=\"outline\" stroke=\"" << (analysis ? "#404040" : "#000")
          << "\" stroke-width=\"" << fixed(analysis ? o.thin_mm : o.thick_mm, 3) << "\" d=\"" << d << "\"/>\n";
    }
    if (o.labels) {
      const double centre = at.x((view.lo.x() + view.hi.x()) / 2);
      out << "<text x=\"" << fixed(centre) << "\" y=\"" << fixed(label_y_mm) << "\" font-size=\"" << fixed(o.font_mm)
          << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" text-anchor=\"middle\" fill=\"#000\""
          << " stroke=\"none\">" << name << "</text>\n";
    }
    out << "</g>\n";
  }

  if (o.scale_bar) {
    // Alternating black and white blocks: 5 for 1 and 5 x 10^k, 4 for 2 x 10^k.
    const double mantissa = bar / std::pow(10.0, std::floor(std::log10(bar) + 1e-9));
    const int blocks = std::abs(mantissa - 2) < 0.5 ? 4 : 5;
    const double x0 = o.margin_mm, block = bar_mm / blocks;
    out << "<g id=\"scale-bar\" inkscape:groupmode=\"layer\" inkscape:label=\"scale bar\" stroke=\"#000\" stroke-width=\""
        << fixed(std::min(o.thin_mm, 0.25), 3) << "\">\n";
    for (int b = 0; b < blocks; ++b)
      out << "<rect x=\"" << fixed(x0 + b * block) << "\" y=\"" << fixed(bar_y_mm) << "\" width=\"" << fixed(block)
          << "\" height=\"" << fixed(bar_height_mm) << "\" fill=\"" << (b % 2 == 0 ? "#000" : "#fff") << "\"/>\n";
    const double text_y = bar_y_mm + bar_height_mm + 1.2 * o.font_mm;
    out << "<g font-size=\"" << fixed(o.font_mm) << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\""
        << " text-anchor=\"middle\" fill=\"#000\" stroke=\"none\">\n"
        << "<text x=\"" << fixed(x0) << "\" y=\"" << fixed(text_y) << "\">0</text>\n"
        << "<text x=\"" << fixed(x0 + bar_mm) << "\" y=\"" << fixed(text_y) << "\">" << xml_escape(bar_label)
        << "</text>\n</g>\n</g>\n";
  }
  out << "</svg>\n";
  result.svg = out.str();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

IllustrationReport write_illustration(const std::string& path, const Cloud& cloud, const std::vector<FeatureLine>& lines,
                                      const IllustrationOptions& options) {
  Illustration drawing = draw_illustration(cloud, lines, options);
  io_detail::AtomicFile file(path, /*binary=*/false);
  file.stream() << drawing.svg;
  file.commit();
  return drawing.report;
}

}  // namespace cloudcurves
