#include <cloudcurves/core/format.h>

#include <cstdio>

namespace cloudcurves {

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::string format_point(const Vec3d& point) {
  return "(" + format_number(point.x()) + ", " + format_number(point.y()) + ", " + format_number(point.z()) + ")";
}

}  // namespace cloudcurves
