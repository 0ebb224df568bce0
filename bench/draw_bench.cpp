// Drawing curves on a 1M-point cloud (the paper's B-spline patch, method.md A.3, 246 x 38 x 102 mm):
// a design polyline of 8 vertices across the patch drawn by each definition, about 200 nodes for
// the spline modes and the explicit mode. The target for Definition 6 is 16 ms per curve (a curve
// following the mouse at 60 fps). Columns: real time per curve (ms), "nodes" per curve. The
// "Overhead" row times everything but the projections (spline, discretisation, smoothing) and
// the "Project200" row 200 projections alone, from 40 mm. "AsGiven" rows interpolate the clicks
// where they are (design_near_cloud = false), the other spline rows 10 spacings in front of the
// cloud (the default). The cloud is indexed as the CLI indexes it (index_cloud: spatial order).
#include <benchmark/benchmark.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/smooth_projection.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/sample/bspline_patch.h>
#include <cloudcurves/spline/discretise.h>
#include <cloudcurves/spline/interpolate.h>

#include <cmath>
#include <cstdlib>
#include <memory>

using namespace cloudcurves;

namespace {

struct Scene {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  std::unique_ptr<ProjectionContext> context;
  DesignPolyline design;
};

const Scene& scene() {
  static const std::unique_ptr<Scene> s = [] {
    auto out = std::make_unique<Scene>();
    sample::SampleOptions o;
    const char* env = std::getenv("DRAW_BENCH_POINTS");
    o.points = env ? static_cast<std::size_t>(std::atoll(env)) : 1000000;
    o.seed = 7;
    out->cloud = sample::sample_bspline_patch(o);
    out->tree = std::make_unique<KdTree>(index_cloud(out->cloud));
    out->context = std::make_unique<ProjectionContext>(out->cloud, *out->tree);
    // 8 clicks in front of the patch (its normal points to -y), a wave across it in x, looking +y
    // with a slight fan like a perspective camera's.
    for (int i = 0; i < 8; ++i) {
      const double x = 25 + 196.0 * i / 7, z = 51 + 25 * std::sin(0.9 * i);
      out->design.vertices.emplace_back(x, -40, z);
      out->design.directions.emplace_back(0.002 * (x - 123), 1, 0.002 * (z - 51));
    }
    return out;
  }();
  return *s;
}

// Options that give about 200 nodes for this design.
DrawOptions options(DrawMode mode) {
  DrawOptions o;
  o.mode = mode;
  o.max_segment_spacings = 21;  // spline modes: about 200 nodes on the 1M-point patch
  o.samples_per_segment = 29;   // explicit: 7 edges x 29 + 1 = 204 nodes
  return o;
}

void draw_bench(benchmark::State& state, DrawMode mode, bool default_options = false) {
  const Scene& s = scene();
  DrawOptions o = default_options ? DrawOptions{} : options(mode);
  o.mode = mode;
  std::size_t nodes = 0, missed = 0;
  for (auto _ : state) {
    DrawnCurve c = draw_curve(*s.context, s.design, o);
    nodes = c.points.size();
    missed = c.missed;
    benchmark::DoNotOptimize(c.points.data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["missed"] = static_cast<double>(missed);
  state.counters["points"] = static_cast<double>(s.cloud.size());
}

void BM_SmoothSpline_Def6(benchmark::State& state) { draw_bench(state, DrawMode::smooth_spline); }
void BM_Spline_Def5(benchmark::State& state) { draw_bench(state, DrawMode::spline); }
void BM_Explicit_Def2(benchmark::State& state) { draw_bench(state, DrawMode::explicit_segments); }
void BM_Subdivide_Def3_Defaults(benchmark::State& state) { draw_bench(state, DrawMode::subdivide, true); }
void BM_Smooth_Def4_Defaults(benchmark::State& state) { draw_bench(state, DrawMode::smooth, true); }
void BM_SmoothSpline_Def6_Defaults(benchmark::State& state) { draw_bench(state, DrawMode::smooth_spline, true); }

// Definitions 5 and 6 with the design spline through the clicks as given (40 mm from the cloud,
// method.md A.7 literally): the same rays, each node's projection starting 40 mm away.
void as_given_bench(benchmark::State& state, DrawMode mode) {
  const Scene& s = scene();
  DrawOptions o = options(mode);
  o.design_near_cloud = false;
  std::size_t nodes = 0;
  for (auto _ : state) {
    DrawnCurve c = draw_curve(*s.context, s.design, o);
    nodes = c.points.size();
    benchmark::DoNotOptimize(c.points.data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
}
void BM_SmoothSpline_Def6_AsGiven(benchmark::State& state) { as_given_bench(state, DrawMode::smooth_spline); }
void BM_Spline_Def5_AsGiven(benchmark::State& state) { as_given_bench(state, DrawMode::spline); }

// Definition 6 without the projections: interpolation, discretisation, smoothing, output spline.
void BM_SmoothSpline_Overhead(benchmark::State& state) {
  const Scene& s = scene();
  const DrawOptions o = options(DrawMode::smooth_spline);
  std::size_t nodes = 0;
  for (auto _ : state) {
    const CurveInterpolation ci = interpolate_curve(s.design.vertices, o.degree);
    const BSplineCurve dirs = interpolate_directions(s.design.directions, ci.params, o.degree);
    DiscretiseOptions d;
    d.tolerance = o.chord_tolerance_spacings * s.context->spacing();
    d.max_segment_length = o.max_segment_spacings * s.context->spacing();
    const CurveDiscretisation disc = discretise(ci.curve, d, ci.params);
    std::vector<Ray> rays(disc.points.size());
    for (std::size_t k = 0; k < rays.size(); ++k) rays[k] = {disc.points[k], evaluate_direction(dirs, disc.params[k])};
    const SmoothProjection sp = smooth_projection(rays, std::vector<double>(rays.size(), 40.0), o.gamma);
    const CurveInterpolation out = interpolate_curve(sp.points, o.degree);
    nodes = rays.size();
    benchmark::DoNotOptimize(out.curve.control.data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
}

void BM_Project200(benchmark::State& state) {
  const Scene& s = scene();
  const DrawOptions o = options(DrawMode::spline);
  const CurveInterpolation ci = interpolate_curve(s.design.vertices, 3);
  std::vector<Ray> rays(200);
  for (std::size_t k = 0; k < rays.size(); ++k) rays[k] = {evaluate(ci.curve, k / 199.0), Vec3d(0, 1, 0)};
  for (auto _ : state) {
    auto r = project_points(*s.context, rays, o.projection);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["nodes"] = 200;
}

}  // namespace

BENCHMARK(BM_SmoothSpline_Def6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Spline_Def5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Explicit_Def2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Subdivide_Def3_Defaults)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Smooth_Def4_Defaults)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SmoothSpline_Def6_Defaults)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SmoothSpline_Def6_AsGiven)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Spline_Def5_AsGiven)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SmoothSpline_Overhead)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Project200)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
