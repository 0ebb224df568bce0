#pragma once
// Shared pieces of the CLI commands: global options, loading a cloud with timing and warnings,
// and the registry type each command file fills in.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/cloud_io.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "progress_bar.h"

namespace cloudcurves::cli {

struct GlobalOptions {
  int threads = 0;     // 0: one per core
  bool quiet = false;  // no progress bar, no warnings
  bool progress() const { return !quiet && stderr_is_terminal(); }
};

// One subcommand: its CLI11 sub-app and what runs when it was chosen (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// Flags shared by every command that reads a cloud.
struct InputOptions {
  bool strict = false;
  bool normals = false;     // XYZ family: columns 4-6 are normals
  bool no_normals = false;  // XYZ family: never read normals
  void add_to(CLI::App& app);
  ReadOptions read_options() const;
};

struct LoadedCloud {
  Cloud cloud;
  ReadReport report;
  double read_seconds = 0;
};

// Reads `path`, printing the reader's warnings to stderr (unless quiet).
LoadedCloud load(const std::string& path, const InputOptions& input, const GlobalOptions& global, ProgressBar& bar);

// Prints "warning: ..." to stderr unless quiet, bytes from files escaped (printable()).
void warn(const GlobalOptions& global, const std::string& message);
void warn_all(const GlobalOptions& global, const std::vector<std::string>& messages);

// Runs `work`; an Error it throws comes out with `path: ` in front unless it names the path
// already: the estimators and the projection speak of their arguments, not of the file.
void naming_file(const std::string& path, const std::function<void()>& work);

Command add_info_command(CLI::App& app, const GlobalOptions& global);
Command add_convert_command(CLI::App& app, const GlobalOptions& global);
Command add_sample_command(CLI::App& app, const GlobalOptions& global);
Command add_project_command(CLI::App& app, const GlobalOptions& global);
Command add_draw_command(CLI::App& app, const GlobalOptions& global);
Command add_serve_command(CLI::App& app, const GlobalOptions& global);
Command add_curvature_command(CLI::App& app, const GlobalOptions& global);
Command add_features_command(CLI::App& app, const GlobalOptions& global);

}  // namespace cloudcurves::cli
