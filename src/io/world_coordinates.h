#pragma once
// Internal: the world coordinates writers put in files. Writers see points in source order
// (input_order empty, see cloud_io.cpp), so one pass through Cloud::exact follows them; those
// points come back as their file had them, the others as origin + float32 position.
#include <cloudcurves/core/cloud.h>

#include <string>

#include "text_reader.h"

namespace cloudcurves::io_detail {

// Whether world coordinates need double precision in a binary file: a global shift, or points
// kept exactly.
inline bool needs_double(const Cloud& cloud) { return !cloud.origin.isZero() || !cloud.exact.empty(); }

class WorldCoordinates {
 public:
  explicit WorldCoordinates(const Cloud& cloud) : cloud_(cloud) {}
  // Point i's world coordinates, and in `exact` whether they are its file's own. Calls must come
  // in increasing i.
  Vec3d at(std::size_t i, bool& exact) {
    const auto& e = cloud_.exact;
    while (next_ < e.size() && e[next_].source < i) ++next_;
    exact = next_ < e.size() && e[next_].source == i;
    return exact ? e[next_].world : Vec3d(cloud_.origin + cloud_.points[i].cast<double>());
  }

 private:
  const Cloud& cloud_;
  std::size_t next_ = 0;
};

// Appends point i's world coordinates, separated by `separator`: exact ones as the shortest text
// that reads back the same doubles, others with `digits` significant digits (world_precision).
inline void append_world(std::string& buffer, WorldCoordinates& world, std::size_t i, int digits, char separator) {
  bool exact = false;
  const Vec3d p = world.at(i, exact);
  for (int a = 0; a < 3; ++a) {
    if (a) buffer += separator;
    append_double(buffer, p[a], exact ? 0 : digits);
  }
}

}  // namespace cloudcurves::io_detail
