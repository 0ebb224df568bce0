#pragma once
// The one exception type of the library: a caller or input mistake (bad argument, unreadable or
// malformed file). Its message names the function or file and the argument, line or byte offset.
// Anything else that escapes the library (std::bad_alloc, logic errors) is an internal failure.
#include <stdexcept>
#include <string>

namespace cloudcurves {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace cloudcurves
