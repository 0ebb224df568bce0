#pragma once
// Internal: paths to remove if the process is stopped by SIGINT, SIGTERM or SIGHUP, so that an
// interrupted write leaves no hidden temporary file or folder behind. Destructors clean up after
// exceptions; this covers the signals that would skip them. (SIGKILL cannot be caught: there,
// only unnamed O_TMPFILE files leave nothing, see AtomicFile.)
#include <string>

namespace cloudcurves::io_detail {

// While alive, `path` (made absolute) is unlinked (a file) or removed if empty (a folder) when
// one of those signals arrives; then the signal's default action runs, so the exit status still
// says which signal stopped the process. Handlers are installed on first use, and only for
// signals whose disposition is the default (a program that ignores SIGHUP keeps ignoring it).
// Files are removed before folders. At most 64 paths are guarded at once; beyond that a guard
// does nothing (the destructors still clean up on every path but a signal).
class TempPathGuard {
 public:
  enum class Kind { file, folder };
  TempPathGuard() = default;
  TempPathGuard(const std::string& path, Kind kind);
  ~TempPathGuard() { release(); }
  TempPathGuard(TempPathGuard&& other) noexcept : slot_(other.slot_) { other.slot_ = -1; }
  TempPathGuard& operator=(TempPathGuard&& other) noexcept;
  TempPathGuard(const TempPathGuard&) = delete;
  TempPathGuard& operator=(const TempPathGuard&) = delete;

  // Stops guarding (the path was renamed into place, or removed).
  void release();

 private:
  int slot_ = -1;
};

}  // namespace cloudcurves::io_detail
