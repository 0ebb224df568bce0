// `cloudcurves sample SHAPE -o OUT`: the built-in sample clouds (deterministic by seed), so the
// demo and tests need no download.
#include <cloudcurves/core/error.h>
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

Cloud make_sample(const SampleCommandOptions& o, std::size_t& ridges_written) {
  sample::SampleOptions s;
  s.points = o.points;
  s.seed = o.seed;
  s.noise = o.noise;
  s.noise_model = o.noise_model == "gaussian" ? sample::NoiseModel::gaussian : sample::NoiseModel::uniform;
  s.normals = o.normals;
  if (o.shape == "patch") return sample::sample_bspline_patch(s);
  if (o.shape == "last") return sample::sample_shoe_last(s);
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
  refuse_overwriting_inputs("sample", {o.mesh}, {o.out, o.ridges});
  std::size_t ridges = 0;
  const Cloud cloud = make_sample(o, ridges);
  WriteOptions w;
  w.ascii = o.ascii;
  warn_all(global, write_cloud(o.out, cloud, w).warnings);
  const std::string what = o.shape == "stone" ? "stone " + (o.family.empty() ? std::string("handaxe") : o.family) : o.shape;
  if (!global.quiet) std::fprintf(stderr, "wrote %zu points (%s) to %s\n", cloud.size(), what.c_str(), o.out.c_str());
  if (!global.quiet && !o.ridges.empty())
    std::fprintf(stderr, "wrote %zu exact ridge curves to %s\n", ridges, o.ridges.c_str());
  return 0;
}

}  // namespace

Command add_sample_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<SampleCommandOptions>();
  CLI::App* sub = app.add_subcommand("sample", "Write a built-in sample cloud (units: mm), or sample a mesh");
  sub->add_option("SHAPE", options->shape,
                  "patch: the Azariadis-Sapidis B-spline test surface (246 x 38 x 102); "
                  "last: a shoe-last-like closed surface; stone: a synthetic knapped stone tool; "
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
  sub->add_flag("--with-normals", options->normals, "Store the exact surface normals");
  sub->add_flag("--ascii", options->ascii, "PLY/PCD: write ascii instead of binary");
  return {sub, [options, &global] { return run_sample(*options, global); }};
}

}  // namespace cloudcurves::cli
