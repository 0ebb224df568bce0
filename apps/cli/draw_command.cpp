// `cloudcurves draw CLOUD --design DESIGN.json --mode MODE -o OUT`: curves drawn onto the cloud
// (SPEC A.5-A.7), one output curve per design polyline, in input order.
#include <cloudcurves/core/error.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/project/camera.h>

#include <cstdio>

#include "cli_common.h"
#include "json_input.h"
#include "projection_flags.h"

namespace cloudcurves::cli {

namespace {

struct DrawCommandOptions {
  std::string cloud, design, out, mode = "smooth-spline";
  double gamma = 0.5;
  int degree = 3;
  ProjectionFlags projection;
  InputOptions input;
};

struct Design {
  std::vector<std::string> ids;
  std::vector<DesignPolyline> polylines;  // world coordinates
};

DesignPolyline polyline_from_pixels(const JsonInput& in, const nlohmann::json& camera, const nlohmann::json& pixels,
                                    const std::string& where) {
  const auto view = in.numbers<16>(in.member(camera, "/camera", "view"), "/camera/view");
  const auto projection = in.numbers<16>(in.member(camera, "/camera", "projection"), "/camera/projection");
  const auto vp = in.numbers<4>(in.member(camera, "/camera", "viewport"), "/camera/viewport");
  const Viewport viewport{vp[0], vp[1], vp[2], vp[3]};
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const auto px = in.numbers<2>(pixels[i], where + "/" + std::to_string(i));
    try {
      rays.push_back(camera_ray(view, projection, viewport, px[0], px[1]).ray);
    } catch (const Error& e) {
      in.fail(where + "/" + std::to_string(i), e.what());
    }
  }
  return design_from_rays(rays);
}

Design read_design(const std::string& path) {
  const JsonInput in(path);
  const auto& list = in.array(in.member(in.root(), "", "polylines"), "/polylines");
  if (list.empty()) in.fail("/polylines", "no polylines");
  const bool has_camera = in.root().contains("camera");
  Design design;
  for (std::size_t c = 0; c < list.size(); ++c) {
    const std::string where = "/polylines/" + std::to_string(c);
    const auto& item = list[c];
    if (!item.is_object()) in.fail(where, "expected an object");
    std::string id;
    if (item.contains("id")) {
      if (!item["id"].is_string() && !item["id"].is_number_integer()) in.fail(where + "/id", "expected a string or integer");
      id = item["id"].is_string() ? item["id"].get<std::string>() : std::to_string(item["id"].get<long long>());
    }
    DesignPolyline poly;
    if (item.contains("pixels")) {
      if (!has_camera) in.fail(where + "/pixels", "pixels need a top-level \"camera\"");
      const auto& pixels = in.array(item["pixels"], where + "/pixels");
      if (pixels.size() < 2) in.fail(where + "/pixels", "at least 2 pixels are needed");
      poly = polyline_from_pixels(in, in.root()["camera"], pixels, where + "/pixels");
    } else {
      const auto& vertices = in.array(in.member(item, where, "vertices"), where + "/vertices");
      if (vertices.size() < 2) in.fail(where + "/vertices", "at least 2 vertices are needed");
      for (std::size_t i = 0; i < vertices.size(); ++i)
        poly.vertices.push_back(in.vec3(vertices[i], where + "/vertices/" + std::to_string(i)));
      if (item.contains("directions")) {
        const auto& dirs = in.array(item["directions"], where + "/directions");
        if (dirs.size() != vertices.size())
          in.fail(where + "/directions", std::to_string(dirs.size()) + " directions for " +
                                             std::to_string(vertices.size()) + " vertices");
        for (std::size_t i = 0; i < dirs.size(); ++i)
          poly.directions.push_back(in.vec3(dirs[i], where + "/directions/" + std::to_string(i)));
      } else {
        poly.directions.push_back(in.vec3(in.member(item, where, "direction"), where + "/direction"));
      }
      for (std::size_t i = 0; i < poly.directions.size(); ++i)
        if (poly.directions[i].norm() == 0)
          in.fail(where + (item.contains("directions") ? "/directions/" + std::to_string(i) : "/direction"), "zero direction");
    }
    design.ids.push_back(id);
    design.polylines.push_back(std::move(poly));
  }
  return design;
}

std::string mode_flag_to_library(const std::string& mode) {
  if (mode == "explicit") return "explicit";
  if (mode == "smooth-spline") return "smooth_spline";
  return mode;
}

int run_draw(const DrawCommandOptions& o, const GlobalOptions& global) {
  if (!(o.gamma >= 0 && o.gamma <= 1)) throw Error("draw: --gamma=" + std::to_string(o.gamma) + " is outside [0, 1]");
  DrawOptions options;
  options.mode = parse_draw_mode(mode_flag_to_library(o.mode));
  options.gamma = o.gamma;
  options.degree = o.degree;
  options.projection = o.projection.options();
  const Design design = read_design(o.design);  // refuse a bad request before loading

  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  const KdTree tree = index_cloud(cloud);
  const ProjectionContext context(cloud, tree);

  std::vector<ExportedCurve> curves;
  for (std::size_t c = 0; c < design.polylines.size(); ++c) {
    DesignPolyline local = design.polylines[c];
    for (auto& v : local.vertices) v -= cloud.origin;
    DrawnCurve drawn;
    try {
      drawn = draw_curve(context, local, options);
    } catch (const Error& e) {
      throw Error(o.design + ": /polylines/" + std::to_string(c) + ": " + e.what());
    }
    if (drawn.status == CurveStatus::failed)
      throw Error(o.design + ": /polylines/" + std::to_string(c) + ": the curve misses the cloud (fewer than 2 nodes hit it)");
    if (drawn.status == CurveStatus::partial)
      warn(global, o.design + ": /polylines/" + std::to_string(c) + ": " + std::to_string(drawn.missed) +
                       " node(s) missed the cloud and were dropped");
    ExportedCurve curve;
    curve.id = design.ids[c];
    curve.status = to_string(drawn.status);
    for (const auto& p : drawn.points) curve.points.push_back(p + cloud.origin);
    curve.spline = drawn.spline;
    for (auto& p : curve.spline.control) p += cloud.origin;
    curves.push_back(std::move(curve));
  }
  CurveExportOptions export_options;
  export_options.background = &cloud;
  nlohmann::json params = {{"mode", o.mode}, {"gamma", o.gamma}, {"degree", o.degree},
                           {"method", to_string(options.projection.method)}, {"cloud", o.cloud}};
  export_options.json_extra = nlohmann::json{{"parameters", params}}.dump();
  write_curves(o.out, curves, export_options);
  if (!global.quiet) std::fprintf(stderr, "drew %zu curve(s); wrote %s\n", curves.size(), o.out.c_str());
  return 0;
}

}  // namespace

Command add_draw_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<DrawCommandOptions>();
  CLI::App* sub = app.add_subcommand("draw", "Draw design polylines onto the cloud (SPEC A.5-A.7)");
  sub->add_option("CLOUD", options->cloud, "Point cloud")->required();
  sub->add_option("--design", options->design,
                  "DESIGN.json: {\"polylines\": [{\"vertices\": [...], \"directions\": [...] | \"direction\": [x, y, z]}]} "
                  "or {\"camera\": {\"view\", \"projection\", \"viewport\"}, \"polylines\": [{\"pixels\": [...]}]}")
      ->required();
  sub->add_option("--mode", options->mode, "explicit (Def. 2), subdivide (Def. 3), smooth (Def. 4), spline (Def. 5), smooth-spline (Def. 6)")
      ->check(CLI::IsMember({"explicit", "subdivide", "smooth", "spline", "smooth-spline"}))
      ->capture_default_str();
  sub->add_option("--gamma", options->gamma, "Smoothness g in [0, 1] of the smooth modes")->capture_default_str();
  sub->add_option("--degree", options->degree, "Spline degree j of the spline modes")->check(CLI::Range(1, 15))->capture_default_str();
  sub->add_option("-o,--output", options->out, "OUT: .obj (v/l), .ply (vertex+edge), .json, .svg (preview), .dxf")->required();
  options->projection.add_to(*sub);
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_draw(*options, global); }};
}

}  // namespace cloudcurves::cli
