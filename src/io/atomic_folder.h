#pragma once
// Internal: an output folder that is replaced as a whole, or not at all. The files go into a
// hidden sibling `.NAME.tmp-PID-NNN/`; commit() swaps it with the target in one rename (Linux
// renameat2 RENAME_EXCHANGE, so readers see the old folder or the new one, never a mix) and
// removes the old contents. A failure or an exception before commit() leaves the target as it
// was and removes the staging folder; so do SIGINT, SIGTERM and SIGHUP (TempPathGuard). After a
// SIGKILL the staging folder stays; the next AtomicFolder on the same target removes staging
// folders whose process is gone.
#include <string>
#include <vector>

#include "temp_cleanup.h"

namespace cloudcurves::io_detail {

class AtomicFolder {
 public:
  // `names`: every file the caller may write into the folder. Throws Error naming the path when
  // the target is a file, or a folder holding anything else (those entries would be lost with the
  // old folder), or when the staging folder cannot be made.
  AtomicFolder(std::string path, std::vector<std::string> names);
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  // Where the files go until commit().
  const std::string& staging() const { return staging_; }
  // Puts the staging folder in place of the target. Throws Error naming the path; the target
  // is then as it was.
  void commit();

 private:
  void remove_folder(const std::string& folder) const;
  std::string shown_, path_, staging_;  // shown_: as given, for messages; path_: absolute
  std::vector<std::string> names_;
  std::vector<TempPathGuard> guards_;  // the staging folder's files, then the folder
  bool committed_ = false;
};

}  // namespace cloudcurves::io_detail
