#include "atomic_file.h"

#include <cloudcurves/core/error.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace cloudcurves::io_detail {

namespace {

std::string errno_text(int error) { return std::strerror(error); }

// A hidden name beside `target` that is not taken yet is not guaranteed, only very likely: the
// caller opens it with O_EXCL (or links to it, which fails on an existing name) and retries.
std::string hidden_name(const std::filesystem::path& dir, const std::filesystem::path& target) {
  static thread_local std::mt19937_64 random{std::random_device{}()};
  return (dir / ("." + target.filename().string() + ".tmp" + std::to_string(random() % 1000000000000ull))).string();
}

int open_unnamed(const std::string& dir) {
#if defined(__linux__) && defined(O_TMPFILE)
  // Linking it later goes through /proc/self/fd; without /proc the unnamed file could not be kept.
  if (access("/proc/self/fd", X_OK) != 0) return -1;
  return ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
#else
  (void)dir;
  return -1;
#endif
}

}  // namespace

AtomicFile::AtomicFile(std::string path, bool /*binary*/, Temporary temporary)
    : path_(std::move(path)), out_(nullptr) {
  namespace fs = std::filesystem;
  const fs::path target(path_);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw Error(path_ + ": is a folder, not a file");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw Error(path_ + ": folder " + dir.string() + " does not exist");
  dir_ = dir.string();
  if (temporary == Temporary::unnamed_if_possible) fd_ = open_unnamed(dir_);
  if (fd_ < 0) {
    for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
      temp_ = hidden_name(dir, target);
      guard_ = TempPathGuard(temp_, TempPathGuard::Kind::file);  // before the file exists
      fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd_ < 0 && errno != EEXIST) break;
    }
    if (fd_ < 0) {
      const int error = errno;
      guard_.release();
      throw Error(path_ + ": cannot create output file: " + errno_text(error));
    }
  }
  buffer_ = std::make_unique<FdStreamBuf>(fd_);
  out_.rdbuf(buffer_.get());
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);  // an unnamed file vanishes with its last descriptor
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

bool AtomicFile::link_into_place() {
  const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
  // Straight to the target when it does not exist yet: one step, nothing named in between.
  if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, path_.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
  if (errno != EEXIST) throw Error(path_ + ": cannot put the file in place: " + errno_text(errno));
  // Replacing a file: link under a hidden name, then rename over the target (rename is atomic).
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp_ = hidden_name(dir_, path_);
    guard_ = TempPathGuard(temp_, TempPathGuard::Kind::file);
    if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, temp_.c_str(), AT_SYMLINK_FOLLOW) == 0) break;
    const int error = errno;
    guard_.release();
    temp_.clear();
    if (error != EEXIST) throw Error(path_ + ": cannot put the file in place: " + errno_text(error));
  }
  if (temp_.empty()) throw Error(path_ + ": cannot find a free temporary name beside it");
  return false;
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_ || buffer_->error() != 0) {
    const int error = buffer_->error();
    throw Error(path_ + ": write failed: " + (error ? errno_text(error) : std::string("stream error")));
  }
  const bool linked_at_target = temp_.empty() && link_into_place();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {  // NFS reports some write errors only here
    const int error = errno;
    if (linked_at_target) ::unlink(path_.c_str());
    throw Error(path_ + ": write failed: " + errno_text(error));
  }
  if (!temp_.empty() && std::rename(temp_.c_str(), path_.c_str()) != 0)
    throw Error(path_ + ": cannot rename temporary file into place: " + errno_text(errno));
  guard_.release();
  committed_ = true;
}

}  // namespace cloudcurves::io_detail
