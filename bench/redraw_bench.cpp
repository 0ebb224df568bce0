// Redrawing a curve after one vertex moves (the page's drag), on the 1M-point sample last
// (redraw_scene.h): for each mode and a 50- and a 200-vertex curve, the full draw (draw_curve) and
// the redraw of a drag step by an IncrementalDrawer (incremental_draw.h), the middle vertex raised
// or lowered by 3 spacings. Prints a table: nodes of the curve, milliseconds (median and largest of
// the repeats; for the redraw also its CPU time on the calling thread, which runs it alone, so that
// other work on the cores does not count), the rays the redraw projected anew (of all it needed), and a redraw of an unchanged
// design (every projection kept: what the drawing costs besides projecting).
//   build/bench/redraw_bench [repeats [mode]]     (REDRAW_BENCH_POINTS=200000 for a smaller last)
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/incremental_draw.h>

#include <cstdio>
#include <cstdlib>

#include "redraw_scene.h"

using namespace cloudcurves;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 11;
  const auto scene = bench::make_last_scene();
  std::printf("cloud: %zu points, spacing %.3f mm; %d repeats\n", scene->cloud.size(), scene->context->spacing(),
              repeats);
  std::printf("%-14s %8s %7s %9s %9s %9s %10s %10s %14s %8s\n", "mode", "vertices", "nodes", "full ms", "full max",
              "redraw ms", "redraw max", "redraw cpu", "projected", "same ms");
  const DrawMode modes[] = {DrawMode::explicit_segments, DrawMode::subdivide, DrawMode::smooth, DrawMode::spline,
                            DrawMode::smooth_spline};
  for (const int vertices : {50, 200}) {
    const int moved = vertices / 2;
    const DesignPolyline designs[2] = {bench::side_curve(*scene, vertices, moved, 3),
                                       bench::side_curve(*scene, vertices, moved, 0)};
    for (const DrawMode mode : modes) {
      if (argc > 2 && parse_draw_mode(argv[2]) != mode) continue;
      DrawOptions options;
      options.mode = mode;
      std::size_t nodes = 0;
      double full_max = 0;
      const double full = bench::median_ms(repeats, [&](int r) {
        nodes = draw_curve(*scene->context, designs[r % 2], options).points.size();
      }, &full_max);
      IncrementalDrawer drawer(*scene->context);
      drawer.draw(designs[1], options);
      RedrawStats stats;
      double redraw_max = 0, redraw_cpu = 0;
      const double redraw = bench::median_ms(repeats, [&](int r) { drawer.draw(designs[r % 2], options, &stats); },
                                             &redraw_max, &redraw_cpu);
      const std::size_t projected = stats.projected, needed = stats.projected + stats.reused;
      drawer.draw(designs[1], options);
      const double same = bench::median_ms(repeats, [&](int) { drawer.draw(designs[1], options); });
      std::printf("%-14s %8d %7zu %9.2f %9.2f %9.2f %10.2f %10.2f %6zu of %5zu %8.2f\n", to_string(mode), vertices,
                  nodes, full, full_max, redraw, redraw_max, redraw_cpu, projected, needed, same);
      std::fflush(stdout);
    }
  }
  return 0;
}
