#pragma once
// The points in the order they were read. A strided sample taken in this order does not depend
// on how the cloud was reordered for its tree (which follows the world axes), so the same points
// are sampled whatever the cloud's pose.
#include <cloudcurves/core/cloud.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

// The stored index of each point, listed in input order: the inverse of cloud.input_order, or
// 0..size-1 when the points are stored as read. Throws Error for a bad input_order.
std::vector<std::uint32_t> in_input_order(const Cloud& cloud);

}  // namespace cloudcurves
