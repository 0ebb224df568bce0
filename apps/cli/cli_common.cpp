#include "cli_common.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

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
  if (!global.quiet) std::fprintf(stderr, "warning: %s\n", printable(message).c_str());
}

void warn_all(const GlobalOptions& global, const std::vector<std::string>& messages) {
  for (const auto& m : messages) warn(global, m);
}

void naming_file(const std::string& path, const std::function<void()>& work) {
  try {
    work();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.compare(0, path.size() + 1, path + ":") == 0) throw;
    throw Error(path + ": " + what);
  }
}

LoadedCloud load(const std::string& path, const InputOptions& input, const GlobalOptions& global, ProgressBar& bar) {
  ReadOptions options = input.read_options();
  options.progress = bar.callback();
  const auto start = std::chrono::steady_clock::now();
  ReadResult result = read_cloud(path, options);
  LoadedCloud loaded;
  loaded.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.clear();
  warn_all(global, result.report.warnings);
  loaded.cloud = std::move(result.cloud);
  loaded.report = std::move(result.report);
  return loaded;
}

}  // namespace cloudcurves::cli
