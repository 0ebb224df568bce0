#pragma once
// The upper median of a sample, found in place: the element that would sit at index size / 2
// after sorting (for an even count the larger of the two middle ones). Reorders `values`.
// Undefined for an empty vector: callers test that first.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace cloudcurves {

template <class T>
T upper_median(std::vector<T>& values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace cloudcurves
