// `cloudcurves features CLOUD -o OUTDIR`: feature lines for illustration (method.md B.1-B.8): the
// per-point estimates, ridge and valley lines, their modification and smoothing; writes
// ridges.obj, valleys.obj, lines.json, illustration.svg and, with --dxf, lines.dxf. The folder
// is replaced as a whole (OutputFolder): a failed run leaves the old one as it was.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/export/feature_export.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/io/atomic_output.h>
#include <cloudcurves/names.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "estimate_flags.h"
#include "number_checks.h"
#include "overwrite_guard.h"

namespace cloudcurves::cli {

namespace {

struct FeaturesCommandOptions {
  std::string cloud, out;
  EstimateFlags estimate;
  FeatureLineOptions lines;
  std::string junctions = to_string(FeatureLineOptions{}.junctions);
  bool no_close = false;
  bool no_place = false, no_trim = false, no_split_lands = false, keep_copies = false, keep_flat = false, keep_borders = false;
  bool keep_outliers = false;
  bool no_denoise = false;
  double noise = 0;  // 0: measured
  std::string strength = "prominence";
  std::vector<double> ring = {6, 12};
  bool dxf = false;
  bool no_svg = false;
  std::string style = to_string(IllustrationOptions{}.style);
  std::string views = "front,back";
  bool no_align = false;
  std::string unit = "mm";
  double scale = 0;  // 0: automatic_scale
  InputOptions input;
};

// Every file the command may write into its folder.
const std::vector<std::string> kOutputNames = {"ridges.obj", "valleys.obj", "lines.json", "lines.dxf",
                                                "illustration.svg"};

// A page larger than this is a scale typed wrong (draw_illustration refuses it too).
constexpr double kMaxDrawingMm = 1e9;
// The library's bounds on lengths in spacings, checked here to name the flag: at these the time
// is about 10 times the default's (200k points: --slice 100 33 s, --ring 6 50 30 s, against 3 s),
// beyond them it would grow with their square (docs/reliability.md).
constexpr double kMaxSliceSpacings = 100;
constexpr double kMaxRingSpacings = 50;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::string> split_views(const std::string& text) {
  std::vector<std::string> views;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string v = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (v != "front" && v != "back" && v != "left" && v != "right")
      throw Error("features: --views: '" + v + "' is not a view (front, back, left, right)");
    views.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return views;
}

int run_features(FeaturesCommandOptions& o, const GlobalOptions& global) {
  if (!(o.ring[1] > o.ring[0]) || o.ring[1] > kMaxRingSpacings)
    throw Error("features: --ring " + format_number(o.ring[0]) + " " + format_number(o.ring[1]) +
                ": OUTER must exceed INNER and be at most " + format_number(kMaxRingSpacings) +
                " spacings (the time grows with the ring's area)");
  FeatureLineOptions lines = o.lines;
  lines.junctions = parse_name<JunctionRule>(o.junctions);
  lines.close_open_ends = !o.no_close;
  lines.place_on_crease = !o.no_place;
  lines.trim_off_crease = !o.no_trim;
  lines.split_lands = !o.no_split_lands;
  if (o.keep_copies) lines.duplicate_spacings = 0;
  if (o.keep_flat) lines.face_turn_sigmas = 0;
  if (o.keep_borders) lines.drop_open_borders = false;
  lines.prominence = o.strength == "prominence";
  lines.ring.inner_spacings = o.ring.at(0);
  lines.ring.outer_spacings = o.ring.at(1);
  validate(lines, "features");
  IllustrationOptions drawing;
  drawing.style = parse_name<IllustrationStyle>(o.style);
  drawing.views = split_views(o.views);
  drawing.align = !o.no_align;
  drawing.unit = o.unit;
  drawing.scale = o.scale > 0 ? o.scale : 1;  // automatic: set once the cloud is loaded
  CurvatureOptions estimate = o.estimate.resolve("features");
  std::vector<std::string> outputs;
  for (const auto& name : kOutputNames) outputs.push_back((std::filesystem::path(o.out) / name).string());
  refuse_overwriting_inputs("features", {o.cloud}, outputs);
  OutputFolder folder(o.out, kOutputNames);  // refuses a folder holding other files

  const auto start = std::chrono::steady_clock::now();
  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  o.estimate.apply_cloud(estimate, cloud, o.cloud);
  const double length = bounding_box(cloud).extent().maxCoeff();
  if (!o.no_svg && o.scale > 0 && !(length * o.scale <= kMaxDrawingMm))
    throw Error("features: --scale " + format_number(o.scale) + " draws " + o.cloud + " (" + format_number(length) + " " + o.unit +
                " long) " + format_number(length * o.scale) + " mm long; a drawing is at most " + format_number(kMaxDrawingMm) + " mm");
  auto t0 = std::chrono::steady_clock::now();
  const KdTree tree = index_cloud(cloud);
  FeatureCleaning cleaning;
  cleaning.remove_outliers = !o.keep_outliers;
  cleaning.denoise = !o.no_denoise;
  cleaning.noise_sigma = o.noise;
  std::unique_ptr<FeaturePipeline> pipeline_owner;
  naming_file(o.cloud, [&] { pipeline_owner = std::make_unique<FeaturePipeline>(cloud, tree, cleaning, bar.callback()); });
  FeaturePipeline& pipeline = *pipeline_owner;
  const double spacing = pipeline.spacing();
  const double index_seconds = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  naming_file(o.cloud, [&] { pipeline.field(estimate, bar.callback()); });
  const double curvature_seconds = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  FeatureLines result;
  naming_file(o.cloud, [&] { result = pipeline.extract(estimate, lines, bar.callback()); });
  const double lines_seconds = seconds_since(t0);
  bar.clear();
  if (pipeline.outliers() > 0)
    warn(global, o.cloud + ": left out " + std::to_string(pipeline.outliers()) +
                     " stray points (isolated, or off the surface of their neighbours; --keep-outliers keeps them)");

  FeatureParameters parameters = pipeline.parameters(estimate, lines, result);
  parameters.cloud = o.cloud;
  FeatureExportOptions out;
  out.dxf = o.dxf;
  out.parameters = &parameters;
  t0 = std::chrono::steady_clock::now();
  write_feature_lines(folder.staging(), cloud, result, out);
  if (!o.no_svg) {
    drawing.spacing = spacing;
    if (!(o.scale > 0)) drawing.scale = automatic_scale(length, drawing.unit);
    if (drawing.style == IllustrationStyle::analysis) cloud.normals = pipeline.normals_per_point();  // shading
    write_illustration((std::filesystem::path(folder.staging()) / "illustration.svg").string(), cloud, result.lines,
                       drawing);
  }
  folder.commit();
  const double write_seconds = seconds_since(t0);
  if (result.report.estimated_points == 0)
    warn(global, o.cloud + ": no point has a curvature estimate (are the points on a line, or too few?): no lines");
  if (!global.quiet) {
    std::size_t ridges = 0, sharp = 0;
    for (const auto& l : result.lines) {
      ridges += l.type == FeatureType::ridge;
      sharp += l.sharp;
    }
    std::fprintf(stderr,
                 "features of %zu points: sigma %.4g%s, %zu ridge and %zu valley lines (%zu sharp), %zu junctions; "
                 "wrote %s\n",
                 cloud.size(), result.report.sigma, result.report.automatic_sigma ? " (automatic)" : "", ridges,
                 result.lines.size() - ridges, sharp, result.report.junctions, o.out.c_str());
    if (o.estimate.timings)
      std::fprintf(stderr, "seconds: read %.2f, index %.2f, curvature %.2f, lines %.2f, write %.2f, total %.2f\n",
                   loaded.read_seconds, index_seconds, curvature_seconds, lines_seconds, write_seconds,
                   seconds_since(start) + loaded.read_seconds);
  }
  return 0;
}

}  // namespace

Command add_features_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<FeaturesCommandOptions>();
  CLI::App* sub = app.add_subcommand("features", "Ridge and valley lines and a line drawing (method.md B.1-B.8)");
  sub->add_option("CLOUD", o->cloud, "Point cloud")->required();
  sub->add_option("-o,--output", o->out,
                  "Output folder: ridges.obj, valleys.obj, lines.json, illustration.svg (and lines.dxf); replaced as "
                  "a whole, so it must hold nothing else")
      ->required();
  sub->add_option("--sigma", o->lines.sigma,
                  "Threshold (1/unit) on the strength of ridge and valley points (method.md B.5); 0 or absent: "
                  "automatic, max(bend / spacing, 4.5 x 1.4826 x MAD of the smaller principal curvature)")
      ->check(non_negative_number());
  sub->add_option("--bend", o->lines.automatic.bend,
                  "Automatic sigma's floor: the least turn of the normal per spacing (radians) of a feature point")
      ->check(number_in(0, 10))
      ->capture_default_str();
  sub->add_option("--strength", o->strength,
                  "prominence: curvature above its surroundings (curved faces give no lines); curvature: kappa "
                  "itself (method.md B.5)")
      ->check(CLI::IsMember({"prominence", "curvature"}))
      ->capture_default_str();
  sub->add_option("--ring", o->ring,
                  "With --strength prominence: the surroundings a point is compared with, the ring between "
                  "INNER and OUTER spacings (noise widths where the measured noise exceeds the spacing)")
      ->expected(2)
      ->check(non_negative_number())
      ->capture_default_str();
  sub->add_option("--axes", o->lines.axes,
                  "local: grow along each point's own line direction (any pose); or slicing axes, letters of xyz "
                  "(method.md B.6; the paper: xy for thin tools)")
      ->capture_default_str();
  sub->add_flag("--keep-outliers", o->keep_outliers,
                "Keep stray points (isolated, or hovering off the surface) instead of leaving them out");
  sub->add_flag("--no-denoise", o->no_denoise,
                "Leave the points where they are, however noisy (by default, where the measured noise exceeds a quarter "
                "spacing, each point is moved onto its face's plane first)");
  sub->add_option("--noise", o->noise,
                  "The scanner's noise (RMS distance from the surface, cloud units) instead of the measured one")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--slice", o->lines.slice_spacings, "Slab thickness d in point spacings (median nearest-neighbour distance; method.md B.6)")
      ->check(number_in(0, kMaxSliceSpacings, /*open_min=*/true))
      ->capture_default_str();
  sub->add_option("--min-line", o->lines.min_line_spacings, "Remove lines shorter than this (spacings)")
      ->check(non_negative_number())
      ->capture_default_str();
  sub->add_option("--min-branch", o->lines.min_branch_spacings,
                  "Remove branches from a free end to a junction shorter than this (spacings)")
      ->check(non_negative_number())
      ->capture_default_str();
  sub->add_option("--sharp-turn", o->lines.sharp_turn_deg,
                  "A line is sharp and drawn thick when the surface turns across it by at least this (degrees): "
                  "a tool's cutting edge, a square edge; not the aretes between flake scars")
      ->check(number_in(0, 180))
      ->capture_default_str();
  sub->add_option("--sharp", o->lines.sharp,
                  "The paper's rule instead (method.md B.7.2): sharp when K(l) is above this (1/unit); 0: by the turn")
      ->check(non_negative_number());
  sub->add_flag("--no-close", o->no_close, "Leave open line ends open (skip method.md B.7.1)");
  // The local mode's stages beyond the paper, each one off (docs/features.md), to see what each
  // does or to compare with the paper's lines through the samples.
  sub->add_flag("--no-place", o->no_place,
                "--axes local: draw the lines through the crest samples instead of moving them onto the crease "
                "between the samples (also leaves the ends that run off the crease)");
  sub->add_flag("--no-trim", o->no_trim, "--axes local: keep the free ends that run off the crease");
  sub->add_flag("--no-split-lands", o->no_split_lands,
                "--axes local: keep one line on a narrow flat between two creases instead of the two creases' lines");
  sub->add_flag("--keep-copies", o->keep_copies,
                "--axes local: keep a line that runs within a spacing of a longer line of its type (a crease drawn twice)");
  sub->add_flag("--keep-flat", o->keep_flat,
                "--axes local: keep a line across which the surface turns no more than across its faces (noise on a face)");
  sub->add_flag("--keep-borders", o->keep_borders,
                "--axes local: keep a line along the border of an open scan (surface on one side of it only)");
  sub->add_option("--junctions", o->junctions,
                  "continue: lines that continue each other through a junction stay one smooth line (the scar "
                  "removed last); split: every junction ends every branch (method.md B.8 as written)")
      ->check(CLI::IsMember(all_names<JunctionRule>()))
      ->capture_default_str();
  sub->add_flag("--dxf", o->dxf, "Also write lines.dxf (R12 3D polylines on RIDGES, RIDGES_SHARP, VALLEYS... layers)");
  sub->add_flag("--no-svg", o->no_svg, "Do not draw illustration.svg");
  sub->add_option("--style", o->style, "lithic: black line drawing; analysis: ridges red, valleys blue over the points")
      ->check(CLI::IsMember(all_names<IllustrationStyle>()))
      ->capture_default_str();
  sub->add_option("--views", o->views, "Views to draw, comma-separated: front, back, left, right")->capture_default_str();
  sub->add_flag("--no-align", o->no_align, "Draw in the cloud's axes instead of its principal axes");
  sub->add_option("--unit", o->unit, "Unit of the cloud, for the scale bar")->capture_default_str();
  sub->add_option("--scale", o->scale,
                  "Drawing millimetres per cloud unit; 0 or absent: 1 for an object 20-400 mm long in mm, else the "
                  "1-2-5 scale that prints it 100-250 mm long")
      ->check(non_negative_number());
  o->estimate.add_to(*sub, "--smooth-sigma");
  o->input.add_to(*sub);
  return {sub, [o, &global] { return run_features(*o, global); }};
}

}  // namespace cloudcurves::cli
