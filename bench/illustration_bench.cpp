// Illustrations of the synthetic stone tool (about 115 x 64 x 25 mm) at 200k and 1M points, its
// 105 ground-truth ridges as lines (tests/support/stone_lines.h): the whole draw_illustration
// (front and back views) in both styles, with the spacing measured (k-d tree over the rasterised
// points) or given (as the features pipeline knows it); and its stages alone: choosing and
// measuring the rasterised points, one view's raster, its outline. Points in the sampler's order
// (random, as scanner files often are); rows "Indexed" in the k-d tree's spatial order as the CLI
// keeps them. Columns: real time (ms); "bytes" the SVG's size.
#include <benchmark/benchmark.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/sample/stone_tool.h>

#include <map>
#include <memory>

#include "../tests/support/stone_lines.h"
#include "export/illustration_internal.h"

using namespace cloudcurves;

namespace {

struct Scene {
  Cloud cloud, indexed;
  std::vector<FeatureLine> lines;
};

const Scene& scene(std::size_t points) {
  static std::map<std::size_t, std::unique_ptr<Scene>> cache;
  auto& s = cache[points];
  if (!s) {
    s = std::make_unique<Scene>();
    const sample::StoneTool tool = sample::make_stone_tool(1);
    sample::SampleOptions o;
    o.points = points;
    o.normals = true;
    s->cloud = sample::sample_stone_tool(tool, o);
    s->indexed = s->cloud;
    index_cloud(s->indexed);
    s->lines = test::stone_feature_lines(tool);
  }
  return *s;
}

void run(benchmark::State& state, IllustrationStyle style, bool given_spacing, bool indexed) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  IllustrationOptions o;
  o.style = style;
  const Cloud& cloud = indexed ? s.indexed : s.cloud;
  if (given_spacing) o.spacing = draw_illustration(cloud, {}, o).report.spacing *
                                 std::sqrt(std::min(1.0, static_cast<double>(o.max_raster_points) / cloud.size()));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const Illustration ill = draw_illustration(cloud, s.lines, o);
    bytes = ill.svg.size();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

void Lithic(benchmark::State& state) { run(state, IllustrationStyle::lithic, false, false); }
void LithicSpacingGiven(benchmark::State& state) { run(state, IllustrationStyle::lithic, true, false); }
void LithicIndexed(benchmark::State& state) { run(state, IllustrationStyle::lithic, false, true); }
void Analysis(benchmark::State& state) { run(state, IllustrationStyle::analysis, false, false); }
void AnalysisIndexed(benchmark::State& state) { run(state, IllustrationStyle::analysis, false, true); }

void StagePointsAndSpacing(benchmark::State& state) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    const auto rp = illustration_detail::raster_points(s.cloud, 250000, false);
    benchmark::DoNotOptimize(illustration_detail::raster_spacing(rp.points));
  }
}

struct ViewSetup {
  illustration_detail::RasterPoints rp;
  illustration_detail::RasterSettings settings;
  illustration_detail::ViewAxes axes;
};
ViewSetup setup(std::size_t points) {
  using namespace illustration_detail;
  const Scene& s = scene(points);
  ViewSetup v;
  v.rp = raster_points(s.cloud, 250000, false);
  const double spacing = raster_spacing(v.rp.points);
  v.settings.spacing = spacing;
  v.settings.cell = 1.5 * spacing;
  v.settings.closing_radius = 4 * spacing;
  v.settings.depth_tolerance = 3 * spacing;
  v.settings.layer_window = 4.5 * spacing;
  v.settings.layer_gap = 3 * spacing;
  v.axes = view_axes(principal_frame(v.rp.points, true), "front");
  return v;
}

void StageRasteriseOneView(benchmark::State& state) {
  const ViewSetup v = setup(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(illustration_detail::rasterise(v.rp, v.axes, v.settings));
}

void StageOutlineOneView(benchmark::State& state) {
  const ViewSetup v = setup(static_cast<std::size_t>(state.range(0)));
  const auto raster = illustration_detail::rasterise(v.rp, v.axes, v.settings);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        illustration_detail::trace_outline(raster.mask, raster.grid, 0.002, 5 * v.settings.spacing, 0.02));
}

}  // namespace

#define SIZES ->Arg(200000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(Lithic) SIZES;
BENCHMARK(LithicSpacingGiven) SIZES;
BENCHMARK(LithicIndexed) SIZES;
BENCHMARK(Analysis) SIZES;
BENCHMARK(AnalysisIndexed) SIZES;
BENCHMARK(StagePointsAndSpacing) SIZES;
BENCHMARK(StageRasteriseOneView) SIZES;
BENCHMARK(StageOutlineOneView) SIZES;
BENCHMARK_MAIN();
