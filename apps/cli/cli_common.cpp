#include "cli_common.h"

#include <chrono>
#include <cstdio>

namespace cloudcurves::cli {

void InputOptions::add_to(CLI::App& app) {
  app.add_flag("--strict", strict, "Refuse points with NaN/Inf coordinates instead of dropping them");
  auto* with = app.add_flag("--normals", normals, "XYZ/TXT/PTS/ASC/CSV: columns 4-6 are nx ny nz");
  app.add_flag("--no-normals", no_normals, "XYZ/TXT/PTS/ASC/CSV: columns 4-6 are never normals")->excludes(with);
}

ReadOptions InputOptions::read_options() const {
  ReadOptions options;
  options.strict = strict;
  if (normals) options.xyz_normals = true;
  if (no_normals) options.xyz_normals = false;
  return options;
}

void warn(const GlobalOptions& global, const std::string& message) {
  if (!global.quiet) std::fprintf(stderr, "warning: %s\n", message.c_str());
}

LoadedCloud load(const std::string& path, const InputOptions& input, const GlobalOptions& global, ProgressBar& bar) {
  ReadOptions options = input.read_options();
  options.progress = bar.callback();
  const auto start = std::chrono::steady_clock::now();
  ReadResult result = read_cloud(path, options);
  LoadedCloud loaded;
  loaded.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.clear();
  for (const auto& w : result.report.warnings) warn(global, w);
  loaded.cloud = std::move(result.cloud);
  loaded.report = std::move(result.report);
  return loaded;
}

}  // namespace cloudcurves::cli
