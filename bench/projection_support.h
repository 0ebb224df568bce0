#pragma once
// Shared by the projection benches: thread CPU time, the paper's patch as a thin or thick cloud,
// the options of one method.
#include <cloudcurves/project/projection.h>
#include <cloudcurves/sample/bspline_patch.h>

#include <cstdint>
#include <ctime>

namespace cloudcurves::bench {

inline double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// N points on the paper's B-spline patch, moved along the normal by noise * U[-1, 1] (method.md A.3).
inline Cloud patch_cloud(std::size_t n, double noise, std::uint64_t seed = 7) {
  sample::SampleOptions o;
  o.points = n;
  o.noise = noise;
  o.seed = seed;
  return sample::sample_bspline_patch(o);
}

inline ProjectionOptions method_options(ProjectionMethod m) {
  ProjectionOptions o;
  o.method = m;
  return o;
}

}  // namespace cloudcurves::bench
