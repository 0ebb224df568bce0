#pragma once
// `cloudcurves serve`: an HTTP server over the library for one loaded cloud at a time. It keeps the
// cloud, its k-d tree and projection context in memory (served_cloud.h), opens another one on
// request (a path or an upload: cloud_opener.h), serves the front end (assets.h) and a JSON API
// (docs/web.md): cloud info and point buffers, projection of rays and camera clicks (method.md A.1-A.4),
// curves drawn onto the cloud (method.md A.5-A.7), design save/load, export (OBJ, PLY, JSON, SVG, DXF)
// and feature-line jobs (feature_jobs.h).
//
// Robustness (docs/reliability.md, "The local server"): every /api/ call carries the run's secret
// token, and only requests whose Host names this server are answered (access.h); request bodies
// are limited as they arrive, chunked or not (request_body.h); JSON requests with an unknown key,
// a wrong type or a value out of range get a 4xx JSON error naming its JSON pointer
// (request_params.h); slow and idle clients cannot hold the request threads (connection_guard.h);
// curves are drawn outside the store's lock, feature jobs on their own thread; only the embedded
// assets and the API are reachable (no file is opened for a request).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/io/cloud_io.h>

#include <memory>
#include <string>

#include "assets.h"
#include "connection_limits.h"
#include "feature_jobs.h"

namespace cloudcurves::server {

struct ServerOptions {
  std::string host = "127.0.0.1";          // address to bind; 0.0.0.0 exposes the server to the network
  int port = 8080;                         // 0: a free port chosen by the system (see port())
  std::size_t max_body_bytes = 8u << 20;   // larger request bodies get 413
  std::size_t max_curves = 256;            // curves held at once
  std::size_t max_vertices = 4096;         // design vertices per curve
  std::size_t max_rays = 100000;           // rays or pixels per /api/project request
  std::size_t max_curve_nodes = 100000;    // nodes per drawn curve (DrawOptions::max_nodes)
  std::size_t max_upload_bytes = std::size_t(2048) << 20;  // a cloud file sent to /api/cloud/upload
  ReadOptions read;                        // how opened and uploaded clouds are read (`serve --strict`...)
  ConnectionLimits connections;            // threads, timeouts, connections per client
  std::string token;                       // what /api/ calls must carry; empty: a random one per run
  bool require_token = true;               // false: no token at all (`serve --no-token`)
  FeatureBackendFactory features;          // empty: make_feature_backend() of this build
  const AssetTable* assets = nullptr;      // nullptr: embedded_assets()
  bool log_requests = false;               // one line per request on stderr
  std::string units = "units";             // the cloud's length unit for /api/info: mm, cm, m, in,
                                           // ft, or "unit"/"units" when unknown (`serve --units`)
};

class Server {
 public:
  // Takes the cloud, indexes it (index_cloud: spatial order) and builds the projection context.
  // `name` is shown by the page (e.g. the file name). Throws Error for an empty cloud.
  Server(Cloud cloud, std::string name, ServerOptions options = {});
  ~Server();  // stops and joins
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds host:port; returns the port. Throws Error when it cannot (port in use, bad address).
  int bind();
  // Serves until stop(); binds first if bind() was not called. Returns false if listening failed.
  bool listen();
  // bind() and listen() on a background thread; returns once the server accepts connections.
  void start();
  // Stops listening (safe from any thread, and more than once, also before listen(), which then
  // returns at once); in-flight requests finish.
  void stop();

  // Replaces the curves by a design, as PUT /api/design does: `design_json` is a DESIGN.json
  // (GET /api/design's answer, or the CLI's), `source` names it in messages. Returns the number
  // of curves. Throws Error (naming `source` and the JSON pointer) for a design that cannot be
  // read or drawn; the curves are then as before. For `serve --design` before listen().
  std::size_t load_design(const std::string& design_json, const std::string& source);

  int port() const;
  std::string url() const;            // http://HOST:PORT/?token=TOKEN (no query without a token)
  const std::string& token() const;   // empty when none is required
  std::shared_ptr<const Cloud> cloud() const;  // the cloud served now (another may be opened)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cloudcurves::server
