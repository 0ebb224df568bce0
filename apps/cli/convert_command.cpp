// `cloudcurves convert IN OUT`: between all supported point formats, keeping normals, colours
// and scalar fields where the target format holds them.
#include <cstdio>

#include "cli_common.h"
#include "overwrite_guard.h"

namespace cloudcurves::cli {

namespace {

struct ConvertOptions {
  std::string in, out;
  bool ascii = false;
  int precision = 9;
  InputOptions input;
};

int run_convert(const ConvertOptions& o, const GlobalOptions& global) {
  format_for_path(o.out);  // refuse a bad extension before reading
  refuse_overwriting_inputs("convert", {o.in}, {o.out});
  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.in, o.input, global, bar);
  WriteOptions w;
  w.ascii = o.ascii;
  w.precision = o.precision;
  warn_all(global, write_cloud(o.out, loaded.cloud, w).warnings);
  if (!global.quiet) std::fprintf(stderr, "wrote %zu points to %s\n", loaded.cloud.size(), o.out.c_str());
  return 0;
}

}  // namespace

Command add_convert_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand("convert", "Convert a cloud between formats (by extension)");
  sub->add_option("IN", options->in, "Input cloud")->required();
  sub->add_option("OUT", options->out, "Output cloud; written atomically, never over IN")->required();
  sub->add_flag("--ascii", options->ascii, "PLY/PCD: write ascii instead of binary");
  sub->add_option("--precision", options->precision, "Significant digits of ascii floats")
      ->check(CLI::Range(1, 17))
      ->capture_default_str();
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_convert(*options, global); }};
}

}  // namespace cloudcurves::cli
