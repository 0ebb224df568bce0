// `cloudcurves draw CLOUD --design DESIGN.json --mode MODE -o OUT`: curves drawn onto the cloud
// (method.md A.5-A.7), one output curve per design polyline, in input order.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/names.h>

#include <cstdio>

#include "cli_common.h"
#include "number_checks.h"
#include "overwrite_guard.h"
#include "requests.h"
#include "projection_flags.h"

namespace cloudcurves::cli {

namespace {

struct DrawCommandOptions {
  std::string cloud, design, out, mode = to_string(DrawOptions{}.mode);
  double gamma = DrawOptions{}.gamma;
  int degree = DrawOptions{}.degree;
  ProjectionFlags projection;
  InputOptions input;
};

int run_draw(const DrawCommandOptions& o, const GlobalOptions& global) {
  if (!(o.gamma >= 0 && o.gamma <= 1)) throw Error("draw: --gamma=" + format_number(o.gamma) + " is outside [0, 1]");
  DrawOptions options;
  options.mode = parse_name<DrawMode>(o.mode);
  options.gamma = o.gamma;
  options.degree = o.degree;
  options.projection = o.projection.options();
  refuse_overwriting_inputs("draw", {o.cloud, o.design}, {o.out});
  const std::vector<app::DesignEntry> design = app::parse_design(app::JsonInput(o.design));  // refuse a bad request before loading

  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  std::unique_ptr<KdTree> tree;
  std::unique_ptr<ProjectionContext> context_owner;
  naming_file(o.cloud, [&] {
    tree = std::make_unique<KdTree>(index_cloud(cloud));
    context_owner = std::make_unique<ProjectionContext>(cloud, *tree);
  });
  const ProjectionContext& context = *context_owner;

  std::vector<ExportedCurve> curves;
  for (std::size_t c = 0; c < design.size(); ++c) {
    DesignPolyline local = design[c].polyline;
    for (auto& v : local.vertices) v -= cloud.origin;
    DrawOptions curve_options = options;
    curve_options.closed = design[c].closed;
    DrawnCurve drawn;
    try {
      drawn = draw_curve(context, local, curve_options);
    } catch (const Error& e) {
      throw Error(o.design + ": /polylines/" + std::to_string(c) + ": " + e.what());
    }
    if (drawn.status == CurveStatus::failed)
      throw Error(o.design + ": /polylines/" + std::to_string(c) + ": the curve misses the cloud (fewer than 2 nodes hit it)");
    if (drawn.status == CurveStatus::partial)
      warn(global, o.design + ": /polylines/" + std::to_string(c) + ": " + std::to_string(drawn.missed) +
                       " node(s) missed the cloud and were dropped");
    curves.push_back(exported_curve(drawn, cloud.origin, design[c].id));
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
  CLI::App* sub = app.add_subcommand("draw", "Draw design polylines onto the cloud (method.md A.5-A.7)");
  sub->add_option("CLOUD", options->cloud, "Point cloud")->required();
  sub->add_option("--design", options->design,
                  "DESIGN.json: {\"polylines\": [{\"vertices\": [...], \"directions\": [...] | \"direction\": [x, y, z], \"closed\"?: bool}]} "
                  "or {\"camera\": {\"view\", \"projection\", \"viewport\"}, \"polylines\": [{\"pixels\": [...]}]}")
      ->required();
  sub->add_option("--mode", options->mode, "explicit (Def. 2), subdivide (Def. 3), smooth (Def. 4), spline (Def. 5), smooth-spline (Def. 6)")
      ->check(CLI::IsMember(all_names<DrawMode>()))
      ->capture_default_str();
  sub->add_option("--gamma", options->gamma, "Smoothness g in [0, 1] of the smooth modes")
      ->check(number_in(0, 1))
      ->capture_default_str();
  sub->add_option("--degree", options->degree, "Spline degree j of the spline modes")->check(CLI::Range(1, 15))->capture_default_str();
  sub->add_option("-o,--output", options->out, "OUT: .obj (v/l), .ply (vertex+edge), .json, .svg (preview), .dxf")->required();
  options->projection.add_to(*sub);
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_draw(*options, global); }};
}

}  // namespace cloudcurves::cli
