// `cloudcurves curvature CLOUD -o OUT`: per-point normals, principal curvatures and directions
// (SPEC B.1-B.4, docs/curvature.md), written as extra float properties beside the original
// points, in the original order.
#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/curvature.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "cli_common.h"

namespace cloudcurves::cli {

namespace {

struct CurvatureCommandOptions {
  std::string cloud, out;
  CurvatureOptions estimate;
  std::string smoothing = "gaussian";
  std::string orient = "outward";
  std::string fit_normals = "quadric";
  std::vector<double> viewpoint;
  bool ascii = false;
  int precision = 9;
  bool timings = false;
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
  CurvatureOptions options = o.estimate;
  options.smoothing.method = o.smoothing == "taubin" ? SmoothingMethod::taubin : SmoothingMethod::gaussian;
  options.fit_normals = o.fit_normals == "pca" ? NormalMethod::pca : NormalMethod::quadric;
  if (o.orient == "input") options.orientation.method = OrientationMethod::input_normals;
  if (o.orient == "viewpoint") {
    if (o.viewpoint.size() != 3) throw Error("curvature: --orient viewpoint needs --viewpoint X Y Z");
    options.orientation.method = OrientationMethod::viewpoint;
  } else if (!o.viewpoint.empty()) {
    throw Error("curvature: --viewpoint is only used with --orient viewpoint");
  }
  validate(options, "curvature");  // refuse bad parameters before loading

  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  if (options.orientation.method == OrientationMethod::input_normals && !cloud.has_normals())
    throw Error(o.cloud + ": --orient input needs normals in the input (PLY nx ny nz; XYZ family: --normals)");
  if (options.orientation.method == OrientationMethod::viewpoint)
    options.orientation.viewpoint = Vec3d(o.viewpoint[0], o.viewpoint[1], o.viewpoint[2]) - cloud.origin;
  const auto start = std::chrono::steady_clock::now();
  const KdTree tree = index_cloud(cloud);
  const double index_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CurvatureField field = estimate_curvature(cloud, tree, options, bar.callback());
  bar.clear();
  const StageSeconds seconds = field.seconds;
  std::map<PointStatus, std::size_t> counts;
  for (PointStatus s : field.status) ++counts[s];
  const std::size_t components = field.components, ambiguous = field.ambiguous_components;
  attach(cloud, field);
  field = CurvatureField{};

  WriteOptions w;
  w.ascii = o.ascii;
  w.precision = o.precision;
  const auto write_start = std::chrono::steady_clock::now();
  write_cloud(o.out, cloud, w);
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  if (!global.quiet) {
    std::fprintf(stderr, "curvature at %zu points:", cloud.size());
    for (const auto& [status, count] : counts) std::fprintf(stderr, " %s %zu", status_name(status), count);
    if (options.orientation.method != OrientationMethod::input_normals)
      std::fprintf(stderr, "; %zu component(s)%s", components, ambiguous ? ", orientation of flat ones by +axis" : "");
    std::fprintf(stderr, "; wrote %s\n", o.out.c_str());
  }
  if (o.timings)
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
      "curvature", "Normals, principal curvatures k1 >= k2 (1/unit, convex positive) and directions (SPEC B.1-B.4)");
  sub->add_option("CLOUD", o->cloud, "Point cloud")->required();
  sub->add_option("-o,--output", o->out,
                  "OUT.ply/.pcd/.xyz...: the input points in their order with nx ny nz, k1 k2, d1x d1y d1z, "
                  "d2x d2y d2z, sp (s_p) and status (0 ok, 1 too few neighbours, 2 no tangent plane, 3 singular fit)")
      ->required();
  sub->add_option("--neighbours", o->estimate.neighbours, "M nearest neighbours (SPEC B.1)")
      ->check(CLI::Range(3, 1000))
      ->capture_default_str();
  sub->add_option("--angle", o->estimate.select_angle_deg, "Angle criterion in degrees, 0 keeps all M (SPEC B.2)")
      ->check(CLI::Range(0.0, 179.0))
      ->capture_default_str();
  sub->add_option("--smooth-iterations", o->estimate.smoothing.iterations, "Smoothing iterations, 0: none (SPEC B.3)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option("--smoothing", o->smoothing, "gaussian, or taubin (lambda then mu per iteration: no shrinking)")
      ->check(CLI::IsMember({"gaussian", "taubin"}))
      ->capture_default_str();
  sub->add_option("--lambda", o->estimate.smoothing.lambda, "Smoothing step, 0 < lambda < 1")->capture_default_str();
  sub->add_option("--mu", o->estimate.smoothing.mu, "Taubin's inflating step, mu < -lambda")->capture_default_str();
  sub->add_option("--sigma", o->estimate.smoothing.sigma_ratio,
                  "Gaussian weight width as a fraction of s_p (each point's farthest kept neighbour)")
      ->capture_default_str();
  sub->add_option("--orient", o->orient,
                  "outward: propagate, then out of each component; viewpoint: propagate, then towards --viewpoint; "
                  "input: the sign of the input normals")
      ->check(CLI::IsMember({"outward", "viewpoint", "input"}))
      ->capture_default_str();
  sub->add_option("--viewpoint", o->viewpoint, "X Y Z of the scanner (cloud coordinates) for --orient viewpoint")
      ->expected(3);
  sub->add_option("--fit-normals", o->fit_normals,
                  "Normals for the fit: quadric (PCA refined by a local quadric) or pca (SPEC B.1 as written)")
      ->check(CLI::IsMember({"quadric", "pca"}))
      ->capture_default_str();
  sub->add_flag("--ascii", o->ascii, "PLY/PCD: write ascii instead of binary");
  sub->add_option("--precision", o->precision, "Significant digits of ascii floats")
      ->check(CLI::Range(1, 17))
      ->capture_default_str();
  sub->add_flag("--timings", o->timings, "Print the seconds of each stage on stderr");
  o->input.add_to(*sub);
  return {sub, [o, &global] { return run_curvature(*o, global); }};
}

}  // namespace cloudcurves::cli
