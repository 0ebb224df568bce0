#pragma once
// Numbers in messages, written one way everywhere: printf's %g ("lambda=1.5", "radius=1e-09"),
// not std::to_string's "1.500000", which also shows a small value as "0.000000".
#include <cloudcurves/core/cloud.h>

#include <string>

namespace cloudcurves {

std::string format_number(double value);
// "(x, y, z)", each as format_number.
std::string format_point(const Vec3d& point);

}  // namespace cloudcurves
