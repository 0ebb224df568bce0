// `cloudcurves sample SHAPE -o OUT`: the built-in sample clouds (deterministic by seed), so the
// demo and tests need no download.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/atomic_output.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/io/polyline_io.h>
#include <cloudcurves/sample/biface.h>
#include <cloudcurves/sample/bspline_patch.h>
#include <cloudcurves/sample/mesh_sampler.h>
#include <cloudcurves/sample/shoe_last.h>
#include <cloudcurves/sample/stone_tool.h>

#include <cstdio>
#include <map>

#include "cli_common.h"
#include "design_json.h"
#include "number_checks.h"
#include "overwrite_guard.h"

namespace cloudcurves::cli {

namespace {

struct SampleCommandOptions {
  std::string shape;
  std::string out;
  std::string mesh;  // shape "mesh": the OFF or OBJ file to sample
  std::string family;  // shape "stone": handaxe (also when empty) or biface
  std::string ridges;  // shape "stone": where to write the exact ridge curves
  std::string design;  // shape "last": where to write the style lines as a DESIGN.json
  sample::ShoeLastShape last;  // shape "last": the measurements (mm)
  std::string side = "right";
  bool last_option = false;    // some option of SHAPE last was given
  std::size_t points = 200000;
  std::uint64_t seed = 1;
  double noise = 0;
  std::string noise_model = "uniform";
  bool normals = false;
  bool ascii = false;
};

sample::StoneTool make_stone(const SampleCommandOptions& o) {
  return o.family == "biface" ? sample::make_biface(o.seed) : sample::make_stone_tool(o.seed);
}

std::size_t write_ridges(const std::string& path, const sample::StoneTool& tool) {
  std::vector<Polyline> lines;
  for (sample::StoneRidge& r : sample::stone_ridges(tool)) lines.push_back({std::move(r.points)});
  write_polylines(path, lines);
  return lines.size();
}

sample::ShoeLast make_last(const SampleCommandOptions& o) {
  sample::ShoeLastShape shape = o.last;
  shape.side = o.side == "left" ? sample::LastSide::left : sample::LastSide::right;
  shape.heel_back = -shape.length * 4.0 / 9.0;  // the origin stays 4/9 of the way from the heel (-120 at 270 mm)
  try {
    return sample::ShoeLast(shape);
  } catch (const Error& e) {
    throw Error(std::string("sample last: ") + e.what());
  }
}

std::size_t write_style_design(const std::string& path, const sample::ShoeLast& last) {
  const std::vector<app::NamedDesign> design = app::style_lines_design(last);
  write_file_atomically(path, app::design_text(design));
  return design.size();
}

void format_for_design(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".json") throw Error("sample last: --design " + path + ": expected a .json file");
}

Cloud make_sample(const SampleCommandOptions& o, std::size_t& ridges_written) {
  sample::SampleOptions s;
  s.points = o.points;
  s.seed = o.seed;
  s.noise = o.noise;
  s.noise_model = o.noise_model == "gaussian" ? sample::NoiseModel::gaussian : sample::NoiseModel::uniform;
  s.normals = o.normals;
  if (o.shape == "patch") return sample::sample_bspline_patch(s);
  if (o.shape == "last") return sample::sample_shoe_last(make_last(o), s);
  if (o.shape == "stone") {
    const sample::StoneTool tool = make_stone(o);
    if (!o.ridges.empty()) ridges_written = write_ridges(o.ridges, tool);
    return sample::sample_stone_tool(tool, s);
  }
  if (o.shape == "mesh") {
    if (o.mesh.empty()) throw Error("sample mesh: --mesh FILE.off|FILE.obj is required");
    return sample::sample_mesh(read_triangle_mesh(o.mesh), s);
  }
  throw Error("sample: unknown shape '" + o.shape + "'");
}

int run_sample(const SampleCommandOptions& o, const GlobalOptions& global) {
  format_for_path(o.out);  // refuse a bad extension before the work
  if (o.shape != "mesh" && !o.mesh.empty()) throw Error("sample " + o.shape + ": --mesh is only for SHAPE mesh");
  if (o.shape != "stone" && !o.family.empty()) throw Error("sample " + o.shape + ": --family is only for SHAPE stone");
  if (o.shape != "stone" && !o.ridges.empty()) throw Error("sample " + o.shape + ": --ridges is only for SHAPE stone");
  if (o.shape != "last" && (o.last_option || !o.design.empty()))
    throw Error("sample " + o.shape + ": --side, --length, --ball-width, --heel-height, --toe-spring and --design are "
                "only for SHAPE last");
  if (!o.design.empty()) format_for_design(o.design);
  refuse_overwriting_inputs("sample", {o.mesh}, {o.out, o.ridges, o.design});
  std::size_t ridges = 0;
  const Cloud cloud = make_sample(o, ridges);
  WriteOptions w;
  w.ascii = o.ascii;
  warn_all(global, write_cloud(o.out, cloud, w).warnings);
  const std::string what = o.shape == "stone" ? "stone " + (o.family.empty() ? std::string("handaxe") : o.family) : o.shape;
  if (!global.quiet) std::fprintf(stderr, "wrote %zu points (%s) to %s\n", cloud.size(), what.c_str(), o.out.c_str());
  if (!global.quiet && !o.ridges.empty())
    std::fprintf(stderr, "wrote %zu exact ridge curves to %s\n", ridges, o.ridges.c_str());
  if (!o.design.empty()) {
    const std::size_t lines = write_style_design(o.design, make_last(o));
    if (!global.quiet) std::fprintf(stderr, "wrote %zu style lines (design) to %s\n", lines, o.design.c_str());
  }
  return 0;
}

}  // namespace

Command add_sample_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<SampleCommandOptions>();
  CLI::App* sub = app.add_subcommand("sample", "Write a built-in sample cloud (units: mm), or sample a mesh");
  sub->add_option("SHAPE", options->shape,
                  "patch: the Azariadis-Sapidis B-spline test surface (246 x 38 x 102); "
                  "last: a right or left shoe last, 270 x 100 x 115 by default (toe spring, heel curve, cone, featherline); stone: a synthetic knapped stone tool; "
                  "mesh: uniform by area over the triangles of --mesh (an OFF or OBJ file, its units)")
      ->required()
      ->check(CLI::IsMember({"patch", "last", "stone", "mesh"}));
  sub->add_option("-o,--output", options->out, "Output cloud (any supported extension)")->required();
  sub->add_option("-n,--points", options->points, "Number of points")->check(CLI::Range(std::size_t{1}, std::size_t{100000000}))->capture_default_str();
  sub->add_option("--seed", options->seed, "Random seed, 0 to 2^64-1")->check(unsigned_integer())->capture_default_str();
  sub->add_option("--noise", options->noise, "Move each point along the normal by noise * d (mm), d as --noise-model says")
      ->check(non_negative_number())
      ->capture_default_str();
  sub->add_option("--noise-model", options->noise_model,
                  "uniform: noise * U[-1, 1]; gaussian: noise * N(0, 1), --noise is the standard deviation")
      ->check(CLI::IsMember({"uniform", "gaussian"}))
      ->capture_default_str();
  sub->add_option("--family", options->family,
                  "SHAPE stone: handaxe (the default: 120 x 70 x 25 blank, about 30 scars) or biface (thin, about "
                  "100 x 61 x 12, about 110 scars, sharp outline)")
      ->check(CLI::IsMember({"handaxe", "biface"}));
  sub->add_option("--ridges", options->ridges,
                  "SHAPE stone: also write the exact ridge curves (every 0.5 mm) to this .obj or .ply polyline file");
  sub->add_option("--mesh", options->mesh, "The mesh for SHAPE mesh (OFF or OBJ faces)");
  auto last_option = [options](CLI::Option* opt) { opt->each([options](const std::string&) { options->last_option = true; }); };
  last_option(sub->add_option("--side", options->side, "SHAPE last: right or left (the mirror image; +y is medial on a right last)")
                  ->check(CLI::IsMember({"right", "left"}))
                  ->capture_default_str());
  last_option(sub->add_option("--length", options->last.length, "SHAPE last: heel back to toe tip, mm")
                  ->check(positive_number())
                  ->capture_default_str());
  last_option(sub->add_option("--ball-width", options->last.ball_width, "SHAPE last: width across the ball, mm")
                  ->check(positive_number())
                  ->capture_default_str());
  last_option(sub->add_option("--heel-height", options->last.heel_height, "SHAPE last: the heel seat above the ground, mm")
                  ->check(non_negative_number())
                  ->capture_default_str());
  last_option(sub->add_option("--toe-spring", options->last.toe_spring, "SHAPE last: the toe tip's bottom above the ground, mm")
                  ->check(non_negative_number())
                  ->capture_default_str());
  sub->add_option("--design", options->design,
                  "SHAPE last: also write its style lines (topline, vamp, quarter lines, featherline) to this "
                  "DESIGN.json for `draw --design` and `serve`");
  sub->add_flag("--with-normals", options->normals, "Store the exact surface normals");
  sub->add_flag("--ascii", options->ascii, "PLY/PCD: write ascii instead of binary");
  return {sub, [options, &global] { return run_sample(*options, global); }};
}

}  // namespace cloudcurves::cli
