#include <cloudcurves/core/parallel.h>

#include <cloudcurves/core/error.h>

#include <string>
#include <thread>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cloudcurves {

void set_thread_count(int threads) {
  if (threads < 0) throw Error("set_thread_count: threads=" + std::to_string(threads) + " is negative");
#ifdef _OPENMP
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  omp_set_num_threads(threads);
#endif
}

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace cloudcurves
