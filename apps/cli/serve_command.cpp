// `cloudcurves serve [CLOUD] [--design DESIGN.json] [--port P] [--host H] [--open] [--token T | --no-token]`:
// loads the cloud (and the design's curves) and serves the web app and its JSON API (apps/server,
// docs/web.md) until Ctrl-C; the page can open other clouds meanwhile. The API wants the run's
// secret token, which the printed address carries.
#include <cstdio>

#include "cli_common.h"

#ifdef CLOUDCURVES_HAVE_SERVER
#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/shoe_last.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "access.h"
#include "design_json.h"
#include "server.h"

extern char** environ;

namespace cloudcurves::cli {

namespace {

constexpr std::size_t kSampleLastPoints = 200000;  // serve without a CLOUD: a scan-like density

struct ServeCommandOptions {
  std::string cloud, design, host = "127.0.0.1";
  int port = 8080;
  bool open = false, log = false, no_token = false;
  std::string token, units = "units";
  double max_body_mb = 8;
  double max_upload_mb = 2048;
  InputOptions input;
};

// Opens `url` in the desktop's browser (xdg-open), without a shell.
void open_browser(const std::string& url, const GlobalOptions& global) {
  pid_t pid;
  const char* argv[] = {"xdg-open", url.c_str(), nullptr};
  if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) {
    warn(global, "--open: cannot run xdg-open; open " + url + " yourself");
    return;
  }
  std::thread([pid] { waitpid(pid, nullptr, 0); }).detach();
}

// The text of a DESIGN.json (the server reads it as PUT /api/design does).
std::string read_design(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("serve: --design " + path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw Error("serve: --design " + path + ": cannot read the file");
  return text.str();
}

int run_serve(const ServeCommandOptions& o, const GlobalOptions& global) {
  if (!(o.max_body_mb > 0 && o.max_body_mb <= 1024))
    throw Error("serve: --max-body-mb=" + std::to_string(o.max_body_mb) + " is outside (0, 1024]");
  if (!(o.max_upload_mb > 0 && o.max_upload_mb <= 1024 * 1024))
    throw Error("serve: --max-upload-mb=" + std::to_string(o.max_upload_mb) + " is outside (0, 1048576]");
  if (!o.token.empty() && !server::valid_token(o.token))
    throw Error("serve: --token must be 1 to 256 of A-Z a-z 0-9 . _ ~ - (it goes into the address as it is)");
  // Ctrl-C and SIGTERM are taken by a waiting thread (blocked here before any thread starts, so
  // every thread inherits the mask), which stops the server cleanly.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::string design, design_source = o.design;
  if (!o.design.empty()) design = read_design(o.design);  // before the cloud: a typo fails at once
  ProgressBar bar(global.progress());
  const bool sample_last = o.cloud.empty();
  LoadedCloud loaded;
  if (sample_last) {
    // No CLOUD: the built-in sample last with its designer's style lines (unless --design gives
    // others), so that the first page a newcomer opens has a last and lines to work on.
    const sample::ShoeLast& last = sample::shoe_last();
    sample::SampleOptions sampling;
    sampling.points = kSampleLastPoints;
    loaded.cloud = sample::sample_shoe_last(last, sampling);
    if (design.empty()) {
      design = app::design_json(app::style_lines_design(last)).dump();
      design_source = "the sample last's style lines";
    }
  } else {
    loaded = load(o.cloud, o.input, global, bar);
  }
  const std::string name = sample_last ? "sample last" : std::filesystem::path(o.cloud).filename().string();
  server::ServerOptions options;
  options.max_upload_bytes = static_cast<std::size_t>(o.max_upload_mb * 1024 * 1024);
  options.read = o.input.read_options();
  options.host = o.host;
  options.port = o.port;
  options.max_body_bytes = static_cast<std::size_t>(o.max_body_mb * 1024 * 1024);
  options.log_requests = o.log;
  options.token = o.token;
  options.require_token = !o.no_token;
  options.units = sample_last && o.units == "units" ? "mm" : o.units;  // the sample last is in mm
  const std::size_t n = loaded.cloud.size();
  server::Server server(std::move(loaded.cloud), name, options);
  if (!design.empty()) {
    const std::size_t curves = server.load_design(design, design_source);
    if (!global.quiet) std::fprintf(stderr, "cloudcurves: %zu curve(s) from %s\n", curves, design_source.c_str());
  }
  server.bind();
  std::printf("cloudcurves: serving %s (%zu points) at %s  (Ctrl-C stops)\n", sample_last ? name.c_str() : o.cloud.c_str(), n,
              server.url().c_str());
  std::fflush(stdout);
  if (!server::is_loopback_address(o.host))
    warn(global, "--host " + o.host + ": the server is reachable from other computers, over plain HTTP" +
                     (o.no_token ? ", and --no-token lets anyone who reaches it read the cloud and change the curves"
                                 : "; anyone who sees the address (its token) can use it"));
  if (o.open) open_browser(server.url(), global);

  std::atomic<bool> signalled{false};
  std::thread waiter([&server, &signalled, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    signalled = true;
    server.stop();
  });
  const bool ok = server.listen();
  if (!signalled) pthread_kill(waiter.native_handle(), SIGTERM);  // wake the waiter
  waiter.join();
  if (!ok && !signalled) throw Error("serve: listening failed");
  if (!global.quiet) std::fprintf(stderr, "cloudcurves: stopped\n");
  return 0;
}

}  // namespace

Command add_serve_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<ServeCommandOptions>();
  CLI::App* sub = app.add_subcommand("serve", "Serve the web app for drawing curves on the cloud in a browser (docs/web.md)");
  sub->add_option("CLOUD", options->cloud,
                  "Point cloud (none: the built-in sample last, " + std::to_string(kSampleLastPoints) +
                      " points in mm, with its designer's style lines)");
  sub->add_option("--design", options->design,
                  "DESIGN.json: curves to draw at the start (as the page's Load design; a bad design stops the start)");
  sub->add_option("--port", options->port, "TCP port (0: any free port)")->check(CLI::Range(0, 65535))->capture_default_str();
  sub->add_option("--host", options->host, "Address to listen on (127.0.0.1: this computer only)")->capture_default_str();
  sub->add_flag("--open", options->open, "Open the page in the desktop's browser (xdg-open)");
  sub->add_option("--max-body-mb", options->max_body_mb, "Largest request body accepted, MiB")->capture_default_str();
  sub->add_option("--units", options->units,
                  "The cloud's length unit, shown with every length in the page (\"units\": unknown)")
      ->check(CLI::IsMember({"mm", "cm", "m", "in", "ft", "unit", "units"}))
      ->capture_default_str();
  sub->add_option("--max-upload-mb", options->max_upload_mb, "Largest cloud file the page may upload, MiB")
      ->capture_default_str();
  sub->add_flag("--log", options->log, "Print one line per request on stderr");
  auto* token = sub->add_option("--token", options->token,
                                "The secret every API call must carry (default: a random one per run, printed in the address)")
                    ->envname("CLOUDCURVES_TOKEN");
  sub->add_flag("--no-token", options->no_token, "Serve the API without a token (scripts on a computer of your own)")
      ->excludes(token);
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_serve(*options, global); }};
}

}  // namespace cloudcurves::cli

#else  // built without the server

namespace cloudcurves::cli {
Command add_serve_command(CLI::App& app, const GlobalOptions&) {
  CLI::App* sub = app.add_subcommand("serve", "Not in this build (configured with CLOUDCURVES_BUILD_SERVER=OFF)");
  sub->allow_extras();
  return {sub, [] {
            std::fprintf(stderr, "error: this cloudcurves was built without the server (CLOUDCURVES_BUILD_SERVER=OFF)\n");
            return 2;
          }};
}
}  // namespace cloudcurves::cli
#endif
