#pragma once
// Progress reporting for long work. A stage calls the callback with a fraction in [0, 1] from the
// thread that started it, at most a few hundred times; an empty callback costs nothing.
#include <functional>
#include <string_view>

namespace cloudcurves {

// (stage name, fraction done in [0, 1])
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

inline void report(const ProgressFn& progress, std::string_view stage, double fraction) {
  if (progress) progress(stage, fraction);
}

}  // namespace cloudcurves
