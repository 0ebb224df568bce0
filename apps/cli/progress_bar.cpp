#include "progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace cloudcurves::cli {

bool stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

ProgressFn ProgressBar::callback() {
  if (!enabled_) return {};
  return [this](std::string_view stage, double fraction) { update(stage, fraction); };
}

void ProgressBar::update(std::string_view stage, double fraction) {
  const auto now = Clock::now();
  if (stage != stage_) {
    clear();
    stage_ = std::string(stage);
    stage_start_ = now;
  }
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  if (elapsed < 0.5) return;
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100) && fraction < 1) return;
  last_draw_ = now;
  fraction = std::clamp(fraction, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '=');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r%-12s [%s] %3d%%  %.1f s", stage_.c_str(), bar.c_str(), static_cast<int>(fraction * 100), elapsed);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::clear() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r%70s\r", "");
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace cloudcurves::cli
