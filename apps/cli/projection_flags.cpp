#include "projection_flags.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/names.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "number_checks.h"

namespace cloudcurves::cli {

void ProjectionFlags::add_to(CLI::App& app) {
  app.add_option("--method", method, "paper: method.md A.3 exactly; robust: scale-aware weights + local surface fit")
      ->check(CLI::IsMember(all_names<ProjectionMethod>()))
      ->capture_default_str();
  app.add_option("--eps", eps, "Stop when a step is shorter than this (cloud units)")
      ->check(positive_number())
      ->capture_default_str();
  app.add_option("--h", h, "paper: length scale of the weights (cloud units; 1 reproduces the paper in mm)")
      ->check(positive_number())
      ->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "Iteration cap per projection")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
}

ProjectionOptions ProjectionFlags::options() const {
  ProjectionOptions o;
  o.method = method == "paper" ? ProjectionMethod::paper : ProjectionMethod::robust;
  o.eps = eps;
  o.h = h;
  o.max_iterations = max_iterations;
  return o;
}

void require_extension(const std::string& path, const std::string& ext) {
  std::string got = std::filesystem::path(path).extension().string();
  std::transform(got.begin(), got.end(), got.begin(), [](unsigned char c) { return std::tolower(c); });
  if (got != ext) throw Error(path + ": expected a " + ext + " file");
}

}  // namespace cloudcurves::cli
