#include <cloudcurves/export/curves.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/io/polyline_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "export/illustration_internal.h"
#include "export/svg_support.h"
#include "io/atomic_file.h"

namespace cloudcurves {

namespace {

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void check_curves(const std::string& path, const std::vector<ExportedCurve>& curves) {
  for (std::size_t c = 0; c < curves.size(); ++c) {
    if (curves[c].points.size() < 2)
      throw Error(path + ": curve " + std::to_string(c) + " has " + std::to_string(curves[c].points.size()) +
                  " point(s); at least 2 are needed");
    for (std::size_t i = 0; i < curves[c].points.size(); ++i)
      if (!curves[c].points[i].allFinite())
        throw Error(path + ": curve " + std::to_string(c) + " point " + std::to_string(i) + " is not finite");
  }
}

nlohmann::json to_json(const Vec3d& p) { return {p.x(), p.y(), p.z()}; }

// A closed curve of at least 3 distinct points: the formats with a closed flag get its points
// without the repeated first one (a "closed" 2-point curve stays an open segment).
bool is_loop(const ExportedCurve& c) { return c.closed && c.points.size() >= 4 && c.points.front() == c.points.back(); }
std::vector<Vec3d> loop_points(const ExportedCurve& c) {
  if (!is_loop(c)) return c.points;
  return std::vector<Vec3d>(c.points.begin(), c.points.end() - 1);
}

void write_json(std::ostream& out, const std::vector<ExportedCurve>& curves, const CurveExportOptions& options) {
  nlohmann::json root = nlohmann::json::object();
  if (!options.json_extra.empty()) root = nlohmann::json::parse(options.json_extra);
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : curves) {
    nlohmann::json j;
    if (!c.id.empty()) j["id"] = c.id;
    if (!c.status.empty()) j["status"] = c.status;
    j["closed"] = c.closed;
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : c.points) pts.push_back(to_json(p));
    j["points"] = std::move(pts);
    if (!c.spline.empty()) {
      nlohmann::json control = nlohmann::json::array();
      for (const auto& p : c.spline.control) control.push_back(to_json(p));
      j["spline"] = {{"degree", c.spline.degree}, {"knots", c.spline.knots}, {"control_points", std::move(control)}};
    }
    list.push_back(std::move(j));
  }
  root["curves"] = std::move(list);
  out << root.dump(1) << '\n';
}

// The view of an SVG preview: looking along the axis of least extent, the other two axes across
// and up (z up where z is one of them), so a last is seen from the side and a patch face on.
struct SvgView {
  int across = 0, up = 1;
  double min_a = 0, min_u = 0, scale = 1;
  int width = 0, height = 0;
  double x(const Vec3d& p) const { return (p[across] - min_a) * scale + 20; }
  double y(const Vec3d& p) const { return height - 20 - (p[up] - min_u) * scale; }
};

SvgView make_view(const std::vector<ExportedCurve>& curves, const CurveExportOptions& options) {
  Box3d box;
  auto grow = [&](const Vec3d& p) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  };
  if (options.background != nullptr && !options.background->empty()) {
    const Box3d b = bounding_box(*options.background);
    grow(b.min);
    grow(b.max);
  }
  for (const auto& c : curves)
    for (const auto& p : c.points) grow(p);
  SvgView v;
  if (box.empty()) {
    v.width = v.height = 100;
    return v;
  }
  const Vec3d e = box.extent();
  int depth = 0;
  for (int a = 1; a < 3; ++a)
    if (e[a] < e[depth]) depth = a;
  v.across = depth == 0 ? 1 : 0;
  v.up = depth == 2 ? 1 : 2;
  const double span_a = std::max(e[v.across], 1e-12), span_u = std::max(e[v.up], 1e-12);
  v.scale = (options.svg_width - 40) / span_a;
  v.width = options.svg_width;
  v.height = static_cast<int>(std::ceil(span_u * v.scale)) + 40;
  v.min_a = box.min[v.across];
  v.min_u = box.min[v.up];
  return v;
}

// The cloud's silhouette in the view: its points (at most svg_max_points, evenly strided) marked on
// a raster of about 4 points a cell, closed by two cells, traced, smoothed over two cells and
// simplified to a quarter pixel
// (illustration_outline.cpp), drawn as one light filled path: a few kB where the dots were 1 MB.
void write_silhouette(std::ostream& out, const Cloud& cloud, const SvgView& v, const CurveExportOptions& options) {
  using illustration_detail::Grid;
  using illustration_detail::Vec2d;
  const std::size_t n = cloud.size(), shown = std::max<std::size_t>(1, std::min(n, options.svg_max_points));
  const double span_a = (v.width - 40) / v.scale, span_u = (v.height - 40) / v.scale;
  // At most about 1000 cells along the longer side (a tall cloud's raster stays small).
  const double cell = std::max({span_a / 500, std::max(span_a, span_u) / 1000,
                                std::sqrt(4 * span_a * std::max(span_u, span_a / 100) / shown), 1e-12});
  const double closing = 2;  // cells
  Grid grid;
  const int pad = static_cast<int>(closing) + 5;
  grid.cell = cell;
  grid.x0 = v.min_a - pad * cell;
  grid.y0 = v.min_u - pad * cell;
  grid.nx = static_cast<int>(std::ceil(span_a / cell)) + 2 * pad + 1;
  grid.ny = static_cast<int>(std::ceil(span_u / cell)) + 2 * pad + 1;
  std::vector<std::uint8_t> occupied(grid.size(), 0);
  for (std::size_t s = 0; s < shown; ++s) {
    const Vec3d p = cloud.world(s * n / shown);
    int i = 0, j = 0;
    if (grid.node(Vec2d(p[v.across], p[v.up]), i, j)) occupied[grid.at(i, j)] = 1;
  }
  const auto mask = illustration_detail::close_mask(occupied, grid.nx, grid.ny, closing);
  const auto loops = illustration_detail::trace_outline(mask, grid, 0.01, 2 * cell, 0.25 / v.scale);
  if (loops.empty()) return;
  out << "<path id=\"cloud-outline\" fill=\"#ebebeb\" stroke=\"#9a9a9a\" stroke-width=\"1\" fill-rule=\"evenodd\" d=\"";
  for (const auto& loop : loops) {
    for (std::size_t k = 0; k < loop.points.size(); ++k) {
      const Vec2d& q = loop.points[k];
      out << (k == 0 ? "M" : "L") << export_detail::fixed((q.x() - v.min_a) * v.scale + 20, 1) << ' '
          << export_detail::fixed(v.height - 20 - (q.y() - v.min_u) * v.scale, 1);
    }
    out << 'Z';
  }
  out << "\"><title>outline of the cloud (" << n << " points)</title></path>\n";
}

void write_svg(std::ostream& out, const std::vector<ExportedCurve>& curves, const CurveExportOptions& options) {
  const SvgView v = make_view(curves, options);
  char buf[128];
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << v.width << "\" height=\"" << v.height
      << "\" viewBox=\"0 0 " << v.width << ' ' << v.height << "\">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const char* axes = "xyz";
  out << "<!-- view: " << axes[v.across] << " across, " << axes[v.up] << " up; 1 unit = " << v.scale << " px -->\n";
  if (options.background != nullptr && !options.background->empty()) write_silhouette(out, *options.background, v, options);
  static const char* colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const char* element = is_loop(curves[c]) ? "polygon" : "polyline";
    out << "<" << element << " fill=\"none\" stroke=\"" << colours[c % 6] << "\" stroke-width=\"2\" points=\"";
    for (const auto& p : loop_points(curves[c])) {
      std::snprintf(buf, sizeof buf, "%.2f,%.2f ", v.x(p), v.y(p));
      out << buf;
    }
    out << "\"";
    if (!curves[c].id.empty())
      out << "><title>" << export_detail::xml_escape(curves[c].id) << "</title></" << element << ">\n";
    else out << "/>\n";
  }
  out << "</svg>\n";
}

// DXF layer names: letters, digits, '_' and '-' only.
std::string layer_name(const std::string& id, std::size_t index) {
  std::string name = id.empty() ? "curve_" + std::to_string(index) : id;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') ch = '_';
  return name;
}

void write_dxf(std::ostream& out, const std::vector<ExportedCurve>& curves) {
  char buf[96];
  auto group = [&](int code, const std::string& value) { out << code << '\n' << value << '\n'; };
  auto coord = [&](int code, double v) {
    std::snprintf(buf, sizeof buf, "%.12g", v);  // 1e-6 at 1e6 (georeferenced) coordinates
    group(code, buf);
  };
  group(0, "SECTION");
  group(2, "HEADER");
  group(9, "$ACADVER");
  group(1, "AC1009");
  group(0, "ENDSEC");
  group(0, "SECTION");
  group(2, "ENTITIES");
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::string layer = layer_name(curves[c].id, c);
    group(0, "POLYLINE");
    group(8, layer);
    group(66, "1");
    coord(10, 0);
    coord(20, 0);
    coord(30, 0);
    group(70, is_loop(curves[c]) ? "9" : "8");  // 3D polyline (+1: closed)
    for (const auto& p : loop_points(curves[c])) {
      group(0, "VERTEX");
      group(8, layer);
      coord(10, p.x());
      coord(20, p.y());
      coord(30, p.z());
      group(70, "32");  // 3D polyline vertex
    }
    group(0, "SEQEND");
    group(8, layer);
  }
  group(0, "ENDSEC");
  group(0, "EOF");
}

// The polylines of OBJ and PLY output, after the checks.
std::vector<Polyline> polylines_of(const std::string& path, const std::vector<ExportedCurve>& curves) {
  if (curves.empty()) throw Error(path + ": no curves to write");
  std::vector<Polyline> lines;
  for (const auto& c : curves) lines.push_back({loop_points(c), is_loop(c)});
  return lines;
}

void check_text_extension(const std::string& path, const std::string& ext) {
  if (ext != ".json" && ext != ".svg" && ext != ".dxf")
    throw Error(path + ": unknown curve output extension '" + ext + "' (expected .obj .ply .json .svg .dxf)");
}

void write_text(std::ostream& out, const std::string& ext, const std::vector<ExportedCurve>& curves,
                const CurveExportOptions& options) {
  if (ext == ".json") write_json(out, curves, options);
  if (ext == ".svg") write_svg(out, curves, options);
  if (ext == ".dxf") write_dxf(out, curves);
}

}  // namespace

ExportedCurve exported_curve(const DrawnCurve& drawn, const Vec3d& origin, std::string id) {
  ExportedCurve curve;
  curve.id = std::move(id);
  curve.status = to_string(drawn.status);
  curve.closed = drawn.closed;
  for (const auto& p : drawn.points) curve.points.push_back(p + origin);
  curve.spline = drawn.spline;
  for (auto& p : curve.spline.control) p += origin;
  return curve;
}

void write_curves(const std::string& path, const std::vector<ExportedCurve>& curves, const CurveExportOptions& options) {
  const std::string ext = extension(path);
  check_curves(path, curves);
  if (ext == ".obj" || ext == ".ply") {
    write_polylines(path, polylines_of(path, curves));
    return;
  }
  check_text_extension(path, ext);
  io_detail::AtomicFile file(path, /*binary=*/false);
  write_text(file.stream(), ext, curves, options);
  file.commit();
}

void write_curves(std::ostream& out, const std::string& name, const std::vector<ExportedCurve>& curves,
                  const CurveExportOptions& options) {
  const std::string ext = extension(name);
  check_curves(name, curves);
  if (ext == ".obj" || ext == ".ply") {
    write_polylines(out, name, polylines_of(name, curves));
    return;
  }
  check_text_extension(name, ext);
  write_text(out, ext, curves, options);
}

}  // namespace cloudcurves
