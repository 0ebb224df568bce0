#include <cloudcurves/export/feature_export.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/io/polyline_io.h>

#include <filesystem>
#include <sstream>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"

namespace cloudcurves {

namespace {

nlohmann::json point_json(const Vec3d& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); }

std::vector<Polyline> polylines_of(const Cloud& cloud, const FeatureLines& lines, FeatureType type) {
  std::vector<Polyline> out;
  for (const auto& line : lines.lines) {
    if (line.type != type || line.polyline.size() < 2) continue;
    Polyline p;
    for (const Vec3d& q : line.polyline) p.points.push_back(cloud.origin + q);
    out.push_back(std::move(p));
  }
  return out;
}

nlohmann::json parameters_json(const FeatureParameters& p) {
  return {{"cloud", p.cloud},
          {"neighbours", p.neighbours},
          {"own_sheet", p.own_sheet},
          {"sheet_cuts", p.sheet_cuts},
          {"select_angle_deg", p.select_angle_deg},
          {"smoothing_iterations", p.smoothing_iterations},
          {"smoothing_adaptive", p.smoothing_adaptive},
          {"noise_ratio", p.noise_ratio},
          {"sigma", p.sigma},
          {"strength", p.prominence ? "prominence" : "curvature"},
          {"ring", {p.ring_inner, p.ring_outer}},
          {"outliers_removed", p.outliers_removed},
          {"noise_sigma", p.noise_sigma},
          {"denoised", p.denoised},
          {"sigma_automatic", p.sigma_automatic},
          {"axes", p.axes},
          {"slice", p.slice},
          {"slice_spacings", p.slice_spacings},
          {"max_axis_angle_deg", p.max_axis_angle_deg},
          {"sharp", p.sharp},
          {"sharp_rule", p.sharp_by_turn ? "turn" : "curvature"},
          {"sharp_turn_deg", p.sharp_turn_deg},
          {"close_open_ends", p.close_open_ends},
          {"junctions", to_string(p.junctions)},
          {"place_on_crease", p.place_on_crease},
          {"trim_off_crease", p.trim_off_crease},
          {"split_lands", p.split_lands},
          {"duplicate_spacings", p.duplicate_spacings},
          {"face_turn_sigmas", p.face_turn_sigmas},
          {"drop_open_borders", p.drop_open_borders}};
}

const char* layer_of(const FeatureLine& line) {
  if (line.type == FeatureType::ridge) return line.sharp ? "RIDGES_SHARP" : "RIDGES";
  return line.sharp ? "VALLEYS_SHARP" : "VALLEYS";
}

// One curve per line of 2 or more points, on its layer (layer_of), world coordinates.
std::vector<ExportedCurve> dxf_curves_of(const Cloud& cloud, const FeatureLines& lines) {
  std::vector<ExportedCurve> curves;
  for (const auto& line : lines.lines) {
    if (line.polyline.size() < 2) continue;
    ExportedCurve c;
    c.id = layer_of(line);
    for (const Vec3d& p : line.polyline) c.points.push_back(cloud.origin + p);
    curves.push_back(std::move(c));
  }
  return curves;
}

}  // namespace

std::string feature_lines_json(const Cloud& cloud, const FeatureLines& lines, const FeatureParameters* parameters) {
  nlohmann::json root;
  if (parameters != nullptr) root["parameters"] = parameters_json(*parameters);
  const FeatureLineReport& r = lines.report;
  root["report"] = {{"sigma", r.sigma},
                    {"sigma_automatic", r.automatic_sigma},
                    {"sharp_threshold", r.sharp},
                    {"spacing", r.spacing},
                    {"slice", r.slice},
                    {"estimated_points", r.estimated_points},
                    {"ridge_points", r.ridge_points},
                    {"valley_points", r.valley_points},
                    {"junctions", r.junctions},
                    {"continued_junctions", r.continued_junctions},
                    {"closed_ends", r.closed_ends},
                    {"facet_stripes", r.facet_stripes},
                    {"border_lines", r.border_lines},
                    {"land_splits", r.land_splits},
                    {"trimmed_points", r.trimmed_points},
                    {"duplicate_lines", r.duplicate_lines},
                    {"flat_lines", r.flat_lines},
                    {"corners", r.corners},
                    {"open_ends", r.open_ends}};
  if (r.face_turn.samples > 0)
    root["report"]["face_turn"] = {{"threshold_deg", r.face_turn.threshold_deg},
                                   {"median_deg", r.face_turn.median_deg},
                                   {"mad_deg", r.face_turn.mad_deg},
                                   {"samples", r.face_turn.samples}};
  if (r.automatic_sigma)
    root["report"]["sigma_rule"] = {{"median", r.sigma_choice.median},
                                    {"mad", r.sigma_choice.mad},
                                    {"noise_floor", r.sigma_choice.noise_floor},
                                    {"bend_floor", r.sigma_choice.bend_floor}};
  nlohmann::json list = nlohmann::json::array();
  std::size_t ridge = 0, valley = 0;
  for (const auto& line : lines.lines) {
    nlohmann::json j;
    j["id"] = std::string(to_string(line.type)) + "-" + std::to_string(line.type == FeatureType::ridge ? ridge++ : valley++);
    j["type"] = to_string(line.type);
    j["sharp"] = line.sharp;
    j["closed"] = line.closed;
    j["mean_curvature"] = line.mean_curvature;
    j["turn_deg"] = std::isfinite(line.turn_deg) ? nlohmann::json(line.turn_deg) : nlohmann::json(nullptr);
    j["junction_ends"] = line.junction_ends;
    nlohmann::json pts = nlohmann::json::array();
    for (const Vec3d& p : line.polyline) pts.push_back(point_json(cloud.origin + p));
    j["points"] = std::move(pts);
    // The cloud points the line was grown through, as indices into the source file's order.
    nlohmann::json source = nlohmann::json::array();
    for (std::uint32_t i : line.points) source.push_back(cloud.input_order.empty() ? i : cloud.input_order[i]);
    j["source_points"] = std::move(source);
    if (!line.spline.empty()) {
      nlohmann::json control = nlohmann::json::array();
      for (const Vec3d& c : line.spline.control) control.push_back(point_json(cloud.origin + c));
      j["spline"] = {{"degree", line.spline.degree}, {"knots", line.spline.knots}, {"control_points", std::move(control)}};
    }
    list.push_back(std::move(j));
  }
  root["lines"] = std::move(list);
  return root.dump(2) + "\n";
}

void write_feature_lines(const std::string& folder, const Cloud& cloud, const FeatureLines& lines,
                         const FeatureExportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    throw Error(folder + ": cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  const std::string json = feature_lines_json(cloud, lines, options.parameters);  // before any file
  const std::filesystem::path dir(folder);
  write_polylines((dir / "ridges.obj").string(), polylines_of(cloud, lines, FeatureType::ridge));
  write_polylines((dir / "valleys.obj").string(), polylines_of(cloud, lines, FeatureType::valley));
  {
    io_detail::AtomicFile out((dir / "lines.json").string(), false);
    out.stream() << json;
    out.commit();
  }
  if (options.dxf) write_curves((dir / "lines.dxf").string(), dxf_curves_of(cloud, lines));
}

std::string feature_lines_dxf(const Cloud& cloud, const FeatureLines& lines) {
  std::ostringstream out;
  write_curves(out, "lines.dxf", dxf_curves_of(cloud, lines));
  return out.str();
}

}  // namespace cloudcurves
