#include <cloudcurves/core/input_order.h>

#include <cloudcurves/core/error.h>

#include <numeric>
#include <string>

namespace cloudcurves {

std::vector<std::uint32_t> in_input_order(const Cloud& cloud) {
  const std::size_t n = cloud.size();
  std::vector<std::uint32_t> out(n);
  if (cloud.input_order.empty()) {
    std::iota(out.begin(), out.end(), 0u);
    return out;
  }
  if (cloud.input_order.size() != n)
    throw Error("in_input_order: input_order has " + std::to_string(cloud.input_order.size()) + " entries for " +
                std::to_string(n) + " points");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t r = cloud.input_order[i];
    if (r >= n || seen[r]) throw Error("in_input_order: input_order is not a permutation (entry " + std::to_string(i) + ")");
    seen[r] = 1;
    out[r] = i;
  }
  return out;
}

}  // namespace cloudcurves
