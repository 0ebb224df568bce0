#pragma once
// A progress bar on stderr for the library's ProgressFn. Drawn only when enabled (stderr is a
// terminal and --quiet is off) and only once a stage has run for half a second, so quick
// commands stay silent; redrawn at most 10 times a second.
#include <cloudcurves/core/progress.h>

#include <chrono>
#include <string>

namespace cloudcurves::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  ~ProgressBar() { clear(); }
  // The callback to hand to library calls (captures this object).
  ProgressFn callback();
  // Erases the bar (before printing other output).
  void clear();

 private:
  void update(std::string_view stage, double fraction);
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  bool drawn_ = false;
  std::string stage_;
  Clock::time_point stage_start_{}, last_draw_{};
};

// True when stderr is a terminal.
bool stderr_is_terminal();

}  // namespace cloudcurves::cli
