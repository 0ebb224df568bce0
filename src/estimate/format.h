#pragma once
// The estimate stages' old name for format_number (core/format.h), left for denoise.cpp and
// noise.cpp until their next change; new code calls format_number.
#include <cloudcurves/core/format.h>

#include <string>

namespace cloudcurves::estimate_detail {

inline std::string num(double value) { return format_number(value); }

}  // namespace cloudcurves::estimate_detail
