#pragma once
// The scene of the redraw benchmarks (redraw_bench.cpp, curve_update_bench.cpp): the sample shoe
// last as `cloudcurves sample last -n 1000000` writes it (REDRAW_BENCH_POINTS overrides the count),
// indexed as the server indexes it, and a designer's curve along its side: vertices on the surface,
// each with the direction from a perspective camera's eye, 500 mm in front of the last.
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/project/projection.h>
#include <cloudcurves/sample/shoe_last.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cloudcurves::bench {

struct LastScene {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  std::unique_ptr<ProjectionContext> context;
  Vec3d eye{15, -500, 40};  // the camera, looking +y at the last's outer side
};

inline std::unique_ptr<LastScene> make_last_scene() {
  auto s = std::make_unique<LastScene>();
  sample::SampleOptions o;
  const char* env = std::getenv("REDRAW_BENCH_POINTS");
  o.points = env ? static_cast<std::size_t>(std::atoll(env)) : 1000000;
  s->cloud = sample::sample_shoe_last(o);
  s->tree = std::make_unique<KdTree>(index_cloud(s->cloud));
  s->context = std::make_unique<ProjectionContext>(s->cloud, *s->tree);
  return s;
}

// The camera ray through the target (x, 0, z) and where it lands on the cloud.
inline Ray camera_ray(const LastScene& s, double x, double z) { return {s.eye, Vec3d(x, 0, z) - s.eye}; }

// A wave from heel to toe along the side (x from -100 to 125 mm, z from 30 down to -8 mm as the
// last's side falls towards the toe, +-6 mm), `vertices`
// clicks: each vertex is its ray's projection onto the cloud, its direction the ray's. `lift`
// (spacings) raises click `moved` before it is cast, which is how the benchmarks move a vertex.
inline DesignPolyline side_curve(const LastScene& s, int vertices, int moved = -1, double lift_spacings = 0) {
  DesignPolyline d;
  for (int i = 0; i < vertices; ++i) {
    const double u = static_cast<double>(i) / (vertices - 1);
    const double x = -100 + 225 * u;
    double z = 30 - 0.17 * (x + 100) + 6 * std::sin(2 * M_PI * 1.5 * u);
    if (i == moved) z += lift_spacings * s.context->spacing();
    const Ray ray = camera_ray(s, x, z);
    const ProjectionResult hit = project_point(*s.context, ray);
    if (hit.status == ProjectionStatus::miss) throw std::runtime_error("side_curve: a click missed the last");
    d.vertices.push_back(hit.point);
    d.directions.push_back(ray.direction);
  }
  return d;
}

// CPU time of the calling thread (ms): the work itself, whatever else shares the cores.
inline double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Milliseconds of f(), the median of `repeats` runs (and the largest in `max_ms`; the median CPU
// time of the calling thread in `cpu_ms`).
template <class F>
double median_ms(int repeats, F&& f, double* max_ms = nullptr, double* cpu_ms = nullptr) {
  std::vector<double> t, cpu;
  for (int r = 0; r < repeats; ++r) {
    const double cpu0 = thread_cpu_ms();
    const auto start = std::chrono::steady_clock::now();
    f(r);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    cpu.push_back(thread_cpu_ms() - cpu0);
  }
  std::sort(t.begin(), t.end());
  std::sort(cpu.begin(), cpu.end());
  if (max_ms) *max_ms = t.back();
  if (cpu_ms) *cpu_ms = cpu[cpu.size() / 2];
  return t[t.size() / 2];
}

}  // namespace cloudcurves::bench
