#pragma once
// Large per-point arrays are filled once, front to back: the readers' (io/cloud_builder.cpp; 10M
// points on a VM: ~350 ms of page faults against ~40 ms of decoding) and the estimation stages'
// (the neighbour table alone is 120 MB at 1M points, first touched in parallel loops). Faulting
// them in 4 KiB pages costs more than some of those stages themselves, so on Linux ask for
// transparent huge pages before the first touch. Only advice: nothing changes where it is not
// honoured.
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cloudcurves::core_detail {

template <typename T>
void advise_huge_pages(std::vector<T>& v) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::size_t bytes = v.capacity() * sizeof(T);
  if (bytes < 2 * kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)v;
#endif
}

// v = n copies of value, with the memory advised before it is touched.
template <typename T>
void assign_large(std::vector<T>& v, std::size_t n, const T& value = T()) {
  std::vector<T>().swap(v);
  v.reserve(n);
  advise_huge_pages(v);
  v.assign(n, value);
}

}  // namespace cloudcurves::core_detail
