#pragma once
// Internal: an output stream buffer over a POSIX file descriptor, so that AtomicFile can write
// to an unnamed O_TMPFILE file (std::ofstream only opens named files). Remembers the first
// write error (errno), which commit() turns into a message.
#include <streambuf>
#include <vector>

namespace cloudcurves::io_detail {

class FdStreamBuf : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd);
  // The errno of the first failed write, 0 if none.
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override;
  int sync() override;
  std::streamsize xsputn(const char* data, std::streamsize size) override;

 private:
  bool write_all(const char* data, std::size_t size);
  bool drain();
  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

}  // namespace cloudcurves::io_detail
