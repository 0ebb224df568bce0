#pragma once
// Numbers in error messages: "lambda=1.5", not std::to_string's "lambda=1.500000".
#include <cstdio>
#include <string>

namespace cloudcurves::estimate_detail {

inline std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

}  // namespace cloudcurves::estimate_detail
