#pragma once
// Internal: an output file that appears at its path only when commit() succeeds. Data goes to a
// temporary file in the same folder, renamed over the target on commit; the destructor removes
// the temporary if commit() was never reached (an exception, a failed write).
#include <fstream>
#include <string>

namespace cloudcurves::io_detail {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path, bool binary = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks for write errors (disk full...), renames. Throws Error naming the path.
  void commit();

 private:
  std::string path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace cloudcurves::io_detail
