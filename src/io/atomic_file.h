#pragma once
// Internal: an output file that appears at its path only when commit() succeeds, whole, or not
// at all. On Linux the data goes to an unnamed O_TMPFILE file in the target's folder, linked and
// renamed into place on commit: nothing is left behind even if the process is killed (SIGKILL
// included). Where the filesystem lacks O_TMPFILE (or /proc is not mounted) it goes to a hidden
// named file `.NAME.tmpNNN` beside the target, removed by the destructor (exceptions) and on
// SIGINT, SIGTERM and SIGHUP (TempPathGuard); only SIGKILL or a crash can leave that one behind.
#include <memory>
#include <ostream>
#include <string>

#include "fd_streambuf.h"
#include "temp_cleanup.h"

namespace cloudcurves::io_detail {

class AtomicFile {
 public:
  enum class Temporary {
    unnamed_if_possible,  // O_TMPFILE where the filesystem has it, else named
    named                 // always the hidden named file (the fallback; tests choose it)
  };
  // `binary` is accepted for symmetry with std::ofstream; POSIX files make no difference.
  explicit AtomicFile(std::string path, bool binary = true, Temporary temporary = Temporary::unnamed_if_possible);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Whether the data is going to an unnamed file (false: the named fallback).
  bool unnamed() const { return temp_.empty(); }
  // Flushes, checks for write errors (disk full...), puts the file in place. Throws Error naming
  // the path; the target is then untouched.
  void commit();

 private:
  // Links the unnamed file at the target (true) or, when the target exists, at a hidden name
  // temp_ to be renamed over it (false).
  bool link_into_place();
  std::string path_, dir_, temp_;  // temp_: the named temporary, empty for an unnamed one
  int fd_ = -1;
  std::unique_ptr<FdStreamBuf> buffer_;
  std::ostream out_;
  TempPathGuard guard_;
  bool committed_ = false;
};

}  // namespace cloudcurves::io_detail
