// The server's PUT /api/curves/ID during a drag, on the 1M-point sample last (redraw_scene.h): the
// request body as the page sends it, parsed (JSON text, then the curve spec), CurveStore::update
// (drawing, then the answer as JSON) and the answer written out as text, each timed apart. The
// middle vertex moves by 3 spacings between requests. Prints a table per mode and vertex count:
// milliseconds (medians of the repeats, each part's and the total's apart) and the answer's size.
//   build/bench/curve_update_bench [repeats]     (REDRAW_BENCH_POINTS=200000 for a smaller last)
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "curve_store.h"
#include "json_input.h"
#include "redraw_scene.h"
#include "requests.h"

using namespace cloudcurves;

namespace {

std::string body_text(const DesignPolyline& d, DrawMode mode) {
  nlohmann::json v = nlohmann::json::array(), n = nlohmann::json::array();
  for (std::size_t i = 0; i < d.vertices.size(); ++i) {
    v.push_back(app::vec3_json(d.vertices[i]));
    n.push_back(app::vec3_json(d.directions[i]));
  }
  return nlohmann::json{{"id", "c1"}, {"vertices", v}, {"directions", n}, {"mode", to_string(mode)},
                        {"gamma", 0.5}, {"degree", 3}}
      .dump();
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 11;
  const auto scene = bench::make_last_scene();
  std::printf("cloud: %zu points, spacing %.3f mm; %d repeats\n", scene->cloud.size(), scene->context->spacing(),
              repeats);
  std::printf("%-14s %8s %7s %9s %9s %9s %9s %10s\n", "mode", "vertices", "nodes", "parse ms", "update ms",
              "dump ms", "total ms", "answer kB");
  const DrawMode modes[] = {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                            DrawMode::smooth_spline};
  for (const int vertices : {50, 200}) {
    const int moved = vertices / 2;
    const DesignPolyline designs[2] = {bench::side_curve(*scene, vertices, moved, 3),
                                       bench::side_curve(*scene, vertices, moved, 0)};
    for (const DrawMode mode : modes) {
      const std::string bodies[2] = {body_text(designs[0], mode), body_text(designs[1], mode)};
      server::CurveStore store(*scene->context, server::CurveLimits{});
      {
        app::JsonInput in = app::JsonInput::from_text(bodies[1], "request");
        store.create(store.parse(in, in.root(), ""));
      }
      std::vector<double> parse, update, dump;
      const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
      const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      std::size_t bytes = 0, nodes = 0;
      const double total = bench::median_ms(repeats, [&](int r) {
        const auto t0 = std::chrono::steady_clock::now();
        app::JsonInput in = app::JsonInput::from_text(bodies[r % 2], "request");
        in.refuse_unknown_members();
        server::CurveSpec spec = store.parse(in, in.root(), "");
        const auto t1 = std::chrono::steady_clock::now();
        const nlohmann::json answer = store.update("c1", std::move(spec));
        const auto t2 = std::chrono::steady_clock::now();
        const std::string text = answer.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        const auto t3 = std::chrono::steady_clock::now();
        parse.push_back(ms(t0, t1));
        update.push_back(ms(t1, t2));
        dump.push_back(ms(t2, t3));
        bytes = text.size();
        nodes = answer["points"].size();
      });
      std::printf("%-14s %8d %7zu %9.2f %9.2f %9.2f %9.2f %10.1f\n", to_string(mode), vertices, nodes,
                  median(parse), median(update), median(dump), total, bytes / 1000.0);
      std::fflush(stdout);
    }
  }
  return 0;
}
