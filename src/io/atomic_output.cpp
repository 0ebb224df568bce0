#include <cloudcurves/io/atomic_output.h>

#include "io/atomic_file.h"
#include "io/atomic_folder.h"

namespace cloudcurves {

void write_file_atomically(const std::string& path, std::string_view text) {
  io_detail::AtomicFile file(path, /*binary=*/false);
  file.stream() << text;
  file.commit();
}

OutputFolder::OutputFolder(std::string path, std::vector<std::string> names)
    : folder_(std::make_unique<io_detail::AtomicFolder>(std::move(path), std::move(names))) {}

OutputFolder::~OutputFolder() = default;

const std::string& OutputFolder::staging() const { return folder_->staging(); }

void OutputFolder::commit() { folder_->commit(); }

}  // namespace cloudcurves
