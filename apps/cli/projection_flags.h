#pragma once
// The projection flags shared by `project` and `draw`, and small output helpers.
#include <cloudcurves/project/projection.h>

#include <CLI/CLI.hpp>
#include <string>

namespace cloudcurves::cli {

struct ProjectionFlags {
  std::string method = "robust";
  double eps = 1e-6;
  double h = 1.0;
  int max_iterations = 100;
  void add_to(CLI::App& app);
  ProjectionOptions options() const;
};

// Throws Error unless `path` ends in `ext` (case-insensitive).
void require_extension(const std::string& path, const std::string& ext);

}  // namespace cloudcurves::cli
