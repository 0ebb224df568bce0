#pragma once
// Refusing outputs that would replace an input (`draw s.ply -o s.ply` once replaced the cloud it
// read), for every command, before any work is done.
#include <string>
#include <vector>

namespace cloudcurves::cli {

// Throws Error naming `command` and the paths when an output is an input, or two outputs are one
// file. Files are compared by identity (device and inode), so another spelling of the path, a
// symbolic or a hard link all count; an output that does not exist yet is compared by its
// resolved path. Empty paths (options not given) are skipped.
void refuse_overwriting_inputs(const std::string& command, const std::vector<std::string>& inputs,
                               const std::vector<std::string>& outputs);

}  // namespace cloudcurves::cli
