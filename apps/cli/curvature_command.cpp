// `cloudcurves curvature CLOUD -o OUT`: per-point normals, principal curvatures and directions
// (method.md B.1-B.4, docs/curvature.md), written as extra float properties beside the original
// points, in the original order.
#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/curvature.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "cli_common.h"
#include "estimate_flags.h"
#include "overwrite_guard.h"

namespace cloudcurves::cli {

namespace {

struct CurvatureCommandOptions {
  std::string cloud, out;
  EstimateFlags estimate;
  bool ascii = false;
  int precision = 9;
  InputOptions input;
};

// Moves the estimates into the cloud's arrays: normals as nx ny nz, the rest as float fields.
void attach(Cloud& cloud, CurvatureField& field) {
  const std::size_t n = cloud.size();
  cloud.normals = std::move(field.normals);
  cloud.set_field("k1", std::move(field.k1));
  cloud.set_field("k2", std::move(field.k2));
  const char* axes = "xyz";
  for (int which = 0; which < 2; ++which) {
    std::vector<Vec3f>& d = which == 0 ? field.d1 : field.d2;
    for (int a = 0; a < 3; ++a) {
      std::vector<float> values(n);
      for (std::size_t i = 0; i < n; ++i) values[i] = d[i][a];
      cloud.set_field(std::string(which == 0 ? "d1" : "d2") + axes[a], std::move(values));
    }
    std::vector<Vec3f>().swap(d);
  }
  cloud.set_field("sp", std::move(field.kept.spacing));
  std::vector<float> status(n);
  for (std::size_t i = 0; i < n; ++i) status[i] = static_cast<float>(field.status[i]);
  cloud.set_field("status", std::move(status));
}

int run_curvature(CurvatureCommandOptions& o, const GlobalOptions& global) {
  const CloudFormat format = format_for_path(o.out);  // refuse a bad extension before the work
  if (format == CloudFormat::off || format == CloudFormat::obj)
    throw Error(o.out + ": " + format_name(format) + " cannot hold the curvature fields; use .ply, .pcd or .xyz/.txt/.csv");
  CurvatureOptions options = o.estimate.resolve("curvature");
  refuse_overwriting_inputs("curvature", {o.cloud}, {o.out});

  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  o.estimate.apply_cloud(options, cloud, o.cloud);
  const auto start = std::chrono::steady_clock::now();
  const KdTree tree = index_cloud(cloud);
  const double index_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CurvatureField field;
  naming_file(o.cloud, [&] { field = estimate_curvature(cloud, tree, options, bar.callback()); });
  bar.clear();
  const StageSeconds seconds = field.seconds;
  std::map<PointStatus, std::size_t> counts;
  for (PointStatus s : field.status) ++counts[s];
  const std::size_t components = field.components, ambiguous = field.ambiguous_components;
  const std::size_t sheet_cuts = field.sheet_cuts;
  attach(cloud, field);
  field = CurvatureField{};

  WriteOptions w;
  w.ascii = o.ascii;
  w.precision = o.precision;
  const auto write_start = std::chrono::steady_clock::now();
  warn_all(global, write_cloud(o.out, cloud, w).warnings);
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  if (!global.quiet) {
    std::fprintf(stderr, "curvature at %zu points:", cloud.size());
    for (const auto& [status, count] : counts) std::fprintf(stderr, " %s %zu", status_name(status), count);
    if (options.orientation.method != OrientationMethod::input_normals)
      std::fprintf(stderr, "; %zu component(s)%s", components, ambiguous ? ", orientation of flat ones by +axis" : "");
    if (sheet_cuts > 0)
      std::fprintf(stderr, "; %zu point(s) next to another sheet, fitted without it", sheet_cuts);
    std::fprintf(stderr, "; wrote %s\n", o.out.c_str());
  }
  if (o.estimate.timings)
    std::fprintf(stderr,
                 "seconds: read %.3f, index %.3f, neighbours %.3f, normals %.3f, selection %.3f, smoothing %.3f, "
                 "renormals %.3f, orientation %.3f, fit %.3f, write %.3f\n",
                 loaded.read_seconds, index_seconds, seconds.neighbours, seconds.normals, seconds.selection,
                 seconds.smoothing, seconds.renormals, seconds.orientation, seconds.fit, write_seconds);
  return 0;
}

}  // namespace

Command add_curvature_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<CurvatureCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "curvature", "Normals, principal curvatures k1 >= k2 (1/unit, convex positive) and directions (method.md B.1-B.4)");
  sub->add_option("CLOUD", o->cloud, "Point cloud")->required();
  sub->add_option("-o,--output", o->out,
                  "OUT.ply/.pcd/.xyz...: the input points in their order with nx ny nz, k1 k2, d1x d1y d1z, "
                  "d2x d2y d2z, sp (s_p) and status (0 ok, 1 too few neighbours, 2 no tangent plane, 3 singular fit)")
      ->required();
  o->estimate.add_to(*sub, "--sigma");
  sub->add_flag("--ascii", o->ascii, "PLY/PCD: write ascii instead of binary");
  sub->add_option("--precision", o->precision, "Significant digits of ascii floats")
      ->check(CLI::Range(1, 17))
      ->capture_default_str();
  o->input.add_to(*sub);
  return {sub, [o, &global] { return run_curvature(*o, global); }};
}

}  // namespace cloudcurves::cli
