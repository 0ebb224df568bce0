// cloudcurves command-line program: parse, call the library, print. Exit codes: 0 success,
// 2 bad input or usage, 1 internal error.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/core/printable.h>

#include <cstdio>
#include <exception>
#include <new>

#include "cli_common.h"

int main(int argc, char** argv) {
  using namespace cloudcurves::cli;
  CLI::App app{"cloudcurves: draw curves onto raw 3D point clouds and extract feature lines from them"};
  app.require_subcommand(1, 1);
  app.fallthrough();  // global options may follow the command name
  GlobalOptions global;
  app.add_option("--threads", global.threads, "Worker threads (0: one per core)")->check(CLI::Range(0, 4096));
  app.add_flag("-q,--quiet", global.quiet, "No progress bar and no warnings on stderr");

  const std::vector<Command> commands = {add_info_command(app, global), add_convert_command(app, global),
                                         add_sample_command(app, global), add_project_command(app, global),
                                         add_draw_command(app, global), add_curvature_command(app, global),
                                         add_features_command(app, global),
                                         add_serve_command(app, global)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    cloudcurves::set_thread_count(global.threads);
    for (const auto& command : commands)
      if (command.app->parsed()) return command.run();
    return 2;
  } catch (const cloudcurves::Error& e) {
    std::fprintf(stderr, "error: %s\n", cloudcurves::printable(e.what()).c_str());  // no escape sequences from files
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", cloudcurves::printable(e.what()).c_str());
    return 1;
  }
}
