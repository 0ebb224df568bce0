#pragma once
// Outputs that appear whole or not at all, for front ends that write files of their own: a
// killed or failed run never leaves half a file, nor a folder mixing old and new files. The
// library's writers (write_cloud, write_curves, write_feature_lines...) already write this way.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves {

namespace io_detail {
class AtomicFolder;
}

// Writes `text` to `path`, which shows the old file or the new one, never a part (an unnamed
// temporary linked into place on Linux; else a hidden temporary renamed over it). Throws Error
// naming the path.
void write_file_atomically(const std::string& path, std::string_view text);

// A folder replaced as a whole: files are written into staging() and appear together on
// commit(); a failure or an exception before that leaves the old folder as it was.
class OutputFolder {
 public:
  // `names`: every file the caller may write into it. Throws Error naming the path when it is a
  // file or a folder holding anything else (that would be lost with the old folder), or when
  // the staging folder cannot be made.
  OutputFolder(std::string path, std::vector<std::string> names);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& staging() const;
  // Puts the staging folder in place of the old one. Throws Error naming the path.
  void commit();

 private:
  std::unique_ptr<io_detail::AtomicFolder> folder_;
};

}  // namespace cloudcurves
