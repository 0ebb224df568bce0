#include "overwrite_guard.h"

#include <cloudcurves/core/error.h>
#include <sys/stat.h>

#include <filesystem>

namespace cloudcurves::cli {

namespace {

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code ea, eb;
  const auto pa = std::filesystem::weakly_canonical(a, ea), pb = std::filesystem::weakly_canonical(b, eb);
  return !ea && !eb && pa == pb;
}

}  // namespace

void refuse_overwriting_inputs(const std::string& command, const std::vector<std::string>& inputs,
                               const std::vector<std::string>& outputs) {
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    if (outputs[o].empty()) continue;
    for (const auto& in : inputs)
      if (!in.empty() && same_file(in, outputs[o]))
        throw Error(command + ": the output " + outputs[o] + " is the input " + in +
                    "; refusing to replace an input (write elsewhere)");
    for (std::size_t p = 0; p < o; ++p)
      if (!outputs[p].empty() && same_file(outputs[p], outputs[o]))
        throw Error(command + ": the outputs " + outputs[p] + " and " + outputs[o] + " are the same file");
  }
}

}  // namespace cloudcurves::cli
