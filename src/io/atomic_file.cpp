#include "atomic_file.h"

#include <cloudcurves/core/error.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace cloudcurves::io_detail {

AtomicFile::AtomicFile(std::string path, bool binary) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const fs::path target(path_);
  if (fs::is_directory(target)) throw Error(path_ + ": is a folder, not a file");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw Error(path_ + ": folder " + dir.string() + " does not exist");
  std::random_device rd;
  temp_ = (dir / ("." + target.filename().string() + ".tmp" + std::to_string(rd()))).string();
  out_.open(temp_, binary ? std::ios::binary | std::ios::out | std::ios::trunc
                          : std::ios::out | std::ios::trunc);
  if (!out_) throw Error(path_ + ": cannot create output file: " + std::strerror(errno));
  out_.exceptions(std::ios::goodbit);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw Error(path_ + ": write failed (disk full or not writable)");
  if (std::rename(temp_.c_str(), path_.c_str()) != 0)
    throw Error(path_ + ": cannot rename temporary file into place: " + std::strerror(errno));
  committed_ = true;
}

}  // namespace cloudcurves::io_detail
