#pragma once
// The parallel loop shape of the estimation stages: points in fixed chunks, dynamically
// scheduled, each chunk writing only its own points' slots (so results do not depend on the
// thread count), with progress reported from the starting thread.
#include <cloudcurves/core/progress.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <string_view>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cloudcurves::estimate_detail {

inline constexpr std::size_t kChunk = 4096;  // points per scheduling unit

inline std::size_t chunk_count(std::size_t n) { return (n + kChunk - 1) / kChunk; }

// Calls body(chunk, begin, end) for every chunk of [0, n), in parallel.
template <class Body>
void for_chunks(std::size_t n, const ProgressFn& progress, std::string_view stage, Body&& body) {
  const std::size_t chunks = chunk_count(n);
  std::atomic<std::size_t> done{0};
  report(progress, stage, 0.0);
#pragma omp parallel for schedule(dynamic, 1) if (chunks > 1)
  for (std::size_t c = 0; c < chunks; ++c) {
    body(c, c * kChunk, std::min(n, (c + 1) * kChunk));
    const std::size_t finished = done.fetch_add(1) + 1;
#ifdef _OPENMP
    if (omp_get_thread_num() == 0)
#endif
      report(progress, stage, static_cast<double>(finished) / static_cast<double>(chunks));
  }
  report(progress, stage, 1.0);
}

}  // namespace cloudcurves::estimate_detail
