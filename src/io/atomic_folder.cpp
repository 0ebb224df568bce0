#include "atomic_folder.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace cloudcurves::io_detail {

namespace fs = std::filesystem;

namespace {

std::string staging_prefix(const fs::path& target) { return "." + target.filename().string() + ".tmp-"; }

// Swaps two paths in one step; false where the kernel or filesystem cannot (errno says why).
bool exchange(const std::string& a, const std::string& b) {
#if defined(__linux__) && defined(RENAME_EXCHANGE)
  return ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
#else
  (void)a, (void)b;
  errno = ENOSYS;
  return false;
#endif
}

// Staging folders of earlier runs on this target whose process no longer exists (SIGKILL).
void remove_abandoned(const fs::path& parent, const fs::path& target, const std::vector<std::string>& names) {
  const std::string prefix = staging_prefix(target);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0 || !entry.is_directory(ec)) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    for (const auto& n : names) fs::remove(entry.path() / n, ec);
    fs::remove(entry.path(), ec);  // only if empty: never anything but our own files
  }
}

}  // namespace

AtomicFolder::AtomicFolder(std::string path, std::vector<std::string> names)
    : shown_(path), names_(std::move(names)) {
  std::error_code ec;
  fs::path target = fs::absolute(fs::path(path), ec).lexically_normal();
  if (ec) throw Error(path + ": cannot make an absolute path of it: " + ec.message());
  if (!target.has_filename()) target = target.parent_path();  // "out/" normalises to "out/"
  if (!target.has_filename()) throw Error(path + ": not a folder name that can be replaced");
  std::error_code link_ec;
  if (fs::is_symlink(target, link_ec)) target = fs::canonical(target, link_ec);  // replace what it points to
  path_ = target.string();
  const fs::path folder(path_);
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec)) throw Error(path + ": exists and is not a folder");
  if (fs::is_directory(folder, ec)) {
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file(ec) && std::find(names_.begin(), names_.end(), name) != names_.end()) continue;
      throw Error(path + ": the folder holds " + quoted_text(name) +
                  ", which this command does not write; the output folder is replaced as a whole, so give a new "
                  "or empty folder, or one holding only an earlier run's output");
    }
  }
  const fs::path parent = folder.parent_path();
  fs::create_directories(parent, ec);  // as write_feature_lines always did; not part of the swap
  if (!fs::is_directory(parent, ec)) throw Error(path + ": cannot create the folder " + parent.string());
  remove_abandoned(parent, folder, names_);
  static thread_local std::mt19937_64 random{std::random_device{}()};
  for (int attempt = 0; attempt < 100 && staging_.empty(); ++attempt) {
    const std::string candidate = (parent / (staging_prefix(folder) + std::to_string(::getpid()) + "-" +
                                             std::to_string(random() % 1000000000ull)))
                                      .string();
    TempPathGuard guard(candidate, TempPathGuard::Kind::folder);
    if (::mkdir(candidate.c_str(), 0777) == 0) {
      staging_ = candidate;
      for (const auto& n : names_)
        guards_.emplace_back((fs::path(staging_) / n).string(), TempPathGuard::Kind::file);
      guards_.push_back(std::move(guard));
    } else if (errno != EEXIST) {
      throw Error(path + ": cannot create a folder beside it: " + std::strerror(errno));
    }
  }
  if (staging_.empty()) throw Error(path + ": cannot find a free temporary name beside it");
}

AtomicFolder::~AtomicFolder() {
  if (!committed_) remove_folder(staging_);
}

void AtomicFolder::remove_folder(const std::string& folder) const {
  std::error_code ec;
  for (const auto& n : names_) fs::remove(fs::path(folder) / n, ec);
  fs::remove(folder, ec);  // fails, harmlessly, if someone put something else there meanwhile
}

void AtomicFolder::commit() {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    if (std::rename(staging_.c_str(), path_.c_str()) != 0)
      throw Error(shown_ + ": cannot rename the output folder into place: " + std::strerror(errno));
  } else if (exchange(staging_, path_)) {
    remove_folder(staging_);  // the old output, now at the staging name
  } else {
    // No exchange here (an old kernel, some network filesystems): the old folder steps aside
    // first, so there is a moment with no folder at the path, but never a mixed one.
    const std::string old = staging_ + "-old";
    if (std::rename(path_.c_str(), old.c_str()) != 0)
      throw Error(shown_ + ": cannot move the old output folder aside: " + std::strerror(errno));
    if (std::rename(staging_.c_str(), path_.c_str()) != 0) {
      const int error = errno;
      std::rename(old.c_str(), path_.c_str());
      throw Error(shown_ + ": cannot rename the output folder into place: " + std::strerror(error));
    }
    remove_folder(old);
  }
  guards_.clear();
  committed_ = true;
}

}  // namespace cloudcurves::io_detail
