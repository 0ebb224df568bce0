#include "server.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/version.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/export/feature_export.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/names.h>
#include <cloudcurves/project/projection.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <httplib.h>
#include <new>
#include <sstream>
#include <thread>

#include "access.h"
#include "connection_guard.h"
#include "curve_store.h"
#include "http_error.h"
#include "request_body.h"
#include "request_form.h"
#include "request_log.h"
#include "request_params.h"
#include "requests.h"

namespace cloudcurves::server {

namespace {

constexpr const char* kJson = "application/json";

// Strings from the request (a path, a query value) may hold bytes that are not UTF-8: they are
// replaced, never a reason to fail.
void send_json(httplib::Response& res, const nlohmann::json& j, int status = 200) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), kJson);
}

// {"error": message, "status": status, "path": JSON pointer of the faulty value ("" = the whole
// body; absent when the fault is not in the body)}.
void send_error(httplib::Response& res, int status, const std::string& message, const std::string* pointer = nullptr) {
  nlohmann::json j = {{"error", message}, {"status", status}};
  if (pointer != nullptr) j["path"] = *pointer;
  send_json(res, j, status);
}

// A positive integer query parameter, or `fallback` when absent.
std::size_t size_param(const httplib::Request& req, const char* name, std::size_t fallback, std::size_t max) {
  if (!req.has_param(name)) return fallback;
  const std::string v = req.get_param_value(name);
  if (v.empty() || v.size() > 12 || !std::all_of(v.begin(), v.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw HttpError(400, std::string("query parameter ") + name + "=\"" + v + "\": expected a positive integer");
  const std::size_t n = std::stoull(v);
  if (n == 0 || n > max)
    throw HttpError(400, std::string("query parameter ") + name + "=" + v + ": expected 1 to " + std::to_string(max));
  return n;
}

// Evenly spread indices: floor(j * n / m), j < m (all n when m >= n). Point buffers, colours and
// fields of one m line up.
std::vector<std::size_t> decimate(std::size_t n, std::size_t m) {
  m = std::min(m, n);
  std::vector<std::size_t> idx(m);
  for (std::size_t j = 0; j < m; ++j)
    idx[j] = static_cast<std::size_t>(static_cast<std::uint64_t>(j) * n / m);  // n, m < 2^32: no overflow
  return idx;
}

// {"explicit": "polyline, explicit (Def. 2)", ...}: the page's menu of modes.
nlohmann::json mode_labels() {
  nlohmann::json labels = nlohmann::json::object();
  for (const Name<DrawMode>& n : names<DrawMode>()) labels[n.name] = n.description;
  return labels;
}

std::vector<std::string> split_ids(const std::string& s) {
  std::vector<std::string> ids;
  std::stringstream in(s);
  std::string id;
  while (std::getline(in, id, ','))
    if (!id.empty()) ids.push_back(id);
  return ids;
}

// Feature lines go out in world coordinates: the cloud's origin + the library's local points.
nlohmann::json job_json(const JobSnapshot& s, const Vec3d& origin) {
  nlohmann::json j = {{"id", s.id},         {"state", to_string(s.state)}, {"stage", s.stage},
                      {"progress", s.progress}, {"seconds", s.seconds},     {"params", params_json(s.params)}};
  if (!s.error.empty()) j["error"] = s.error;
  if (s.result) {
    nlohmann::json lines = nlohmann::json::array();
    for (const FeatureLine& l : s.result->lines.lines) {
      if (l.polyline.size() < 2) continue;
      nlohmann::json pts = nlohmann::json::array();
      for (const Vec3d& q : l.polyline) pts.push_back(app::vec3_json(origin + q));
      lines.push_back({{"kind", to_string(l.type)}, {"strength", l.mean_curvature}, {"sharp", l.sharp},
                       {"points", std::move(pts)}});
    }
    j["lines"] = std::move(lines);
    j["sigma"] = s.result->sigma;
    if (s.result->automatic_sigma > 0) j["automatic_sigma"] = s.result->automatic_sigma;
  }
  return j;
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  std::string name;
  Cloud cloud;
  KdTree tree;
  ProjectionContext context;
  CurveStore curves;
  std::unique_ptr<FeatureJobs> features;
  const AssetTable* assets;
  GuardedHttpServer http;
  AccessPolicy access;
  std::atomic<int> port{-1};
  std::atomic<bool> stopped{false};
  std::thread thread;

  Impl(Cloud c, std::string n, ServerOptions o)
      : options(std::move(o)),
        name(std::move(n)),
        cloud(std::move(c)),
        tree(index_cloud(cloud)),
        context(cloud, tree),
        curves(context, CurveLimits{options.max_curves, options.max_vertices, options.max_curve_nodes}),
        assets(options.assets ? options.assets : &embedded_assets()),
        http(options.connections) {
    access.bind_host = options.host;
    if (options.require_token) {
      if (!options.token.empty() && !valid_token(options.token))
        throw Error("serve: the token must be 1 to 256 of A-Z a-z 0-9 . _ ~ -");
      access.token = options.token.empty() ? random_token() : options.token;
    }
    FeatureBackendFactory factory = options.features ? options.features : make_feature_backend();
    if (factory) {
      std::unique_ptr<FeatureBackend> backend = factory(cloud, tree);
      if (backend) features = std::make_unique<FeatureJobs>(std::move(backend));
    }
    routes();
  }

  // Runs a handler, turning exceptions into JSON errors; the server keeps running whatever it
  // throws. A body left unread when it fails closes the connection after the answer.
  template <class F>
  void answer(const httplib::Request& req, httplib::Response& res, const bool& body_read, F f) noexcept {
    try {
      try {
        f();
        return;
      } catch (const HttpError& e) {
        send_error(res, e.status(), e.what(), e.pointer().empty() ? nullptr : &e.pointer());
        if (e.status() == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"cloudcurves\"");
      } catch (const app::JsonError& e) {
        send_error(res, 400, e.what(), &e.pointer());
      } catch (const Error& e) {
        send_error(res, 400, e.what());
      } catch (const std::bad_alloc&) {
        send_error(res, 503, "out of memory");
      } catch (const std::exception& e) {
        send_error(res, 500, std::string("internal error: ") + e.what());
      }
      if (!body_read && has_body(req)) GuardedHttpServer::close_after_response(res);
    } catch (...) {
      res.status = 500;  // not even the error could be written
    }
  }

  // A handler of a request without a body (GET, DELETE).
  template <class F>
  httplib::Server::Handler guard(F f) {
    return [this, f](const httplib::Request& req, httplib::Response& res) {
      const bool body_read = false;
      answer(req, res, body_read, [&] { f(req, res); });
    };
  }

  // A handler of a JSON body (POST, PUT): reads it within max_body_bytes, parses it with unknown
  // members refused and hands it over.
  template <class F>
  httplib::Server::HandlerWithContentReader with_json(F f) {
    return [this, f](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
      bool body_read = false;
      answer(req, res, body_read, [&] {
        const std::string text = read_body(req, res, reader, options.max_body_bytes);
        body_read = true;
        app::JsonInput in = app::JsonInput::from_text(text, "request");
        in.refuse_unknown_members();
        f(req, res, in);
      });
    };
  }

  // Before routing, before any body is read: who asks (access.h) and how (request_form.h).
  httplib::Server::HandlerResponse screen(const httplib::Request& req, httplib::Response& res) {
    bool refused = true;
    const bool body_read = false;
    answer(req, res, body_read, [&] {
      check_access(req, access);
      check_form(req);
      refused = false;
    });
    return refused ? httplib::Server::HandlerResponse::Handled : httplib::Server::HandlerResponse::Unhandled;
  }

  nlohmann::json info() const {
    const Box3d box = bounding_box(cloud);
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& f : cloud.fields) fields.push_back(f.name);
    return {{"name", name},
            {"points", cloud.size()},
            {"origin", app::vec3_json(cloud.origin)},
            {"bbox", {{"min", app::vec3_json(box.min)}, {"max", app::vec3_json(box.max)}}},
            {"spacing", context.spacing()},
            {"units", options.units},
            {"colours", cloud.has_colours()},
            {"fields", fields},
            {"modes", all_names<DrawMode>()},
            {"mode_labels", mode_labels()},
            {"methods", all_names<ProjectionMethod>()},
            {"formats", {"obj", "ply", "json", "svg", "dxf"}},
            {"defaults",
             {{"mode", to_string(DrawOptions{}.mode)},
              {"gamma", DrawOptions{}.gamma},
              {"degree", DrawOptions{}.degree},
              {"method", to_string(ProjectionOptions{}.method)}}},
            {"limits",
             {{"max_body_bytes", options.max_body_bytes},
              {"max_curves", options.max_curves},
              {"max_vertices", options.max_vertices},
              {"max_rays", options.max_rays}}},
            {"features", {{"available", features != nullptr}}},
            {"version", kVersion}};
  }

  void features_or_501() const {
    if (!features)
      throw HttpError(501, "feature lines are not available in this server (no feature backend)");
  }

  void export_curves(const httplib::Request& req, httplib::Response& res) {
    const std::string format = req.has_param("format") ? req.get_param_value("format") : "obj";
    if (format != "obj" && format != "ply" && format != "json" && format != "svg" && format != "dxf")
      throw HttpError(400, "format=\"" + format + "\": expected obj, ply, json, svg or dxf");
    std::vector<ExportedCurve> list = curves.exported(split_ids(req.get_param_value("ids")));
    const bool with_lines = !req.has_param("lines") || req.get_param_value("lines") != "0";
    if (with_lines && features) {
      JobSnapshot s;
      if (features->latest_done(s) && s.result) {
        std::size_t k = 0;
        for (const FeatureLine& l : s.result->lines.lines) {
          if (l.polyline.size() < 2) continue;
          ExportedCurve c;
          c.status = to_string(l.type);
          c.id = c.status + "_" + std::to_string(k++);
          for (const Vec3d& q : l.polyline) c.points.push_back(cloud.origin + q);
          list.push_back(std::move(c));
        }
      }
    }
    if (list.empty()) throw HttpError(409, "nothing to export: no curve has 2 or more points yet");
    CurveExportOptions eo;
    eo.background = &cloud;
    eo.json_extra = nlohmann::json{{"cloud", name}}.dump();
    std::ostringstream out;
    write_curves(out, "curves." + format, list, eo);
    const std::string bytes = out.str();
    const char* mime = format == "json"  ? kJson
                       : format == "svg" ? "image/svg+xml"
                       : format == "dxf" ? "application/dxf"
                       : format == "ply" ? "application/octet-stream"
                                         : "text/plain";
    res.set_header("Content-Disposition", "attachment; filename=\"curves." + format + "\"");
    res.set_content(bytes, mime);
  }

  void routes() {
    httplib::Server& s = http;
    s.Get("/api/info", guard([this](const httplib::Request&, httplib::Response& res) { send_json(res, info()); }));

    s.Get("/api/points", guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto idx = decimate(cloud.size(), size_param(req, "max", cloud.size(), 1u << 30));
      std::string bytes(idx.size() * 12, '\0');
      float* out = reinterpret_cast<float*>(bytes.data());
      for (std::size_t j = 0; j < idx.size(); ++j) std::memcpy(out + 3 * j, cloud.points[idx[j]].data(), 12);
      res.set_header("X-Point-Count", std::to_string(idx.size()));
      res.set_header("X-Total-Points", std::to_string(cloud.size()));
      res.set_content(bytes, "application/octet-stream");
    }));

    s.Get("/api/colours", guard([this](const httplib::Request& req, httplib::Response& res) {
      if (!cloud.has_colours()) throw HttpError(404, "the cloud has no colours");
      const auto idx = decimate(cloud.size(), size_param(req, "max", cloud.size(), 1u << 30));
      std::string bytes(idx.size() * 3, '\0');
      for (std::size_t j = 0; j < idx.size(); ++j) {
        const Rgb8 c = cloud.colours[idx[j]];
        bytes[3 * j] = static_cast<char>(c.r);
        bytes[3 * j + 1] = static_cast<char>(c.g);
        bytes[3 * j + 2] = static_cast<char>(c.b);
      }
      res.set_content(bytes, "application/octet-stream");
    }));

    s.Get("/api/field", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::string field_name = req.get_param_value("name");
      const ScalarField* f = cloud.field(field_name);
      // "curvature": the feature curvature of the last feature extraction, unless the cloud has a
      // field of that name.
      std::shared_ptr<const std::vector<float>> kappa;
      if (f == nullptr && field_name == "curvature" && features) {
        kappa = features->curvature();
        if (!kappa) throw HttpError(404, "no curvature yet: run feature extraction first");
      } else if (f == nullptr) {
        throw HttpError(404, "no field \"" + field_name + "\"");
      }
      const std::vector<float>& values = f ? f->values : *kappa;
      const auto idx = decimate(cloud.size(), size_param(req, "max", cloud.size(), 1u << 30));
      std::string bytes(idx.size() * 4, '\0');
      float* out = reinterpret_cast<float*>(bytes.data());
      for (std::size_t j = 0; j < idx.size(); ++j) out[j] = values[idx[j]];
      res.set_content(bytes, "application/octet-stream");
    }));

    s.Post("/api/project", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      const ProjectRequest request = parse_project_request(in, options.max_rays);
      ProjectionOptions po;
      po.method = request.method;
      std::vector<Ray> local;
      local.reserve(request.rays.size());
      for (const Ray& r : request.rays) local.push_back(world_to_local(r, cloud.origin));
      const std::vector<ProjectionResult> results = project_points(context, local, po);
      nlohmann::json points = nlohmann::json::array();
      for (const auto& r : results) points.push_back(app::projection_json(r, cloud.origin));
      nlohmann::json out = {{"points", std::move(points)}, {"method", to_string(po.method)}};
      if (request.from_pixels) {
        nlohmann::json rj = nlohmann::json::array();
        for (const Ray& r : request.rays)
          rj.push_back({{"p", app::vec3_json(r.origin)}, {"n", app::vec3_json(r.direction.normalized())}});
        out["rays"] = std::move(rj);
      }
      send_json(res, out);
    }));

    s.Get("/api/curves", guard([this](const httplib::Request&, httplib::Response& res) { send_json(res, curves.list()); }));
    s.Post("/api/curves", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, curves.create(curves.parse(in, in.root(), "")), 201);
    }));
    const std::string id_pattern = "/api/curves/([A-Za-z0-9_.-]{1,64})";
    s.Get(id_pattern, guard([this](const httplib::Request& req, httplib::Response& res) {
      send_json(res, curves.get(req.matches[1]));
    }));
    s.Put(id_pattern, with_json([this](const httplib::Request& req, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, curves.update(req.matches[1], curves.parse(in, in.root(), "")));
    }));
    s.Delete(id_pattern, guard([this](const httplib::Request& req, httplib::Response& res) {
      curves.remove(req.matches[1]);
      send_json(res, {{"deleted", std::string(req.matches[1])}});
    }));
    s.Post(id_pattern + "/mirror", with_json([this](const httplib::Request& req, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, curves.mirror(req.matches[1], parse_mirror_request(in)), 201);
    }));

    s.Get("/api/design", guard([this](const httplib::Request&, httplib::Response& res) {
      nlohmann::json d = curves.design();
      d["cloud"] = name;
      send_json(res, d);
    }));
    s.Put("/api/design", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, curves.replace_all(parse_design_request(in, options.max_vertices)));
    }));

    s.Get("/api/export", guard([this](const httplib::Request& req, httplib::Response& res) { export_curves(req, res); }));

    s.Get("/api/features", guard([this](const httplib::Request&, httplib::Response& res) {
      features_or_501();
      nlohmann::json j = {{"available", true}, {"defaults", params_json(FeatureParams{})}};
      JobSnapshot latest;
      if (features->latest_done(latest)) j["latest"] = latest.id;
      send_json(res, j);
    }));
    s.Post("/api/features", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      features_or_501();
      const FeatureParams params = parse_feature_params(in, context.spacing());
      const std::uint64_t id = features->start(params);
      send_json(res, {{"job", id}, {"url", "/api/features/jobs/" + std::to_string(id)}}, 202);
    }));
    s.Get("/api/features/jobs/([0-9]{1,18})", guard([this](const httplib::Request& req, httplib::Response& res) {
      features_or_501();
      JobSnapshot snap;
      if (!features->snapshot(std::stoull(req.matches[1]), snap))
        throw HttpError(404, "no feature job " + std::string(req.matches[1]));
      send_json(res, job_json(snap, cloud.origin));
    }));
    // The latest finished job's lines as `cloudcurves features` writes lines.json: the same
    // document, parameters included, for the same parameters.
    s.Get("/api/features/lines.json", guard([this](const httplib::Request&, httplib::Response& res) {
      features_or_501();
      JobSnapshot latest;
      if (!features->latest_done(latest) || !latest.result) throw HttpError(409, "no finished feature job yet");
      FeatureParameters parameters = latest.result->parameters;
      parameters.cloud = name;
      res.set_header("Content-Disposition", "attachment; filename=\"lines.json\"");
      res.set_content(feature_lines_json(cloud, latest.result->lines, &parameters), kJson);
    }));
    s.Delete("/api/features/jobs/([0-9]{1,18})", guard([this](const httplib::Request& req, httplib::Response& res) {
      features_or_501();
      if (!features->cancel(std::stoull(req.matches[1])))
        throw HttpError(404, "no feature job " + std::string(req.matches[1]));
      send_json(res, {{"cancelled", std::stoull(req.matches[1])}});
    }));

    // Everything else under GET: the embedded front end, by exact path.
    s.Get(".*", guard([this](const httplib::Request& req, httplib::Response& res) {
      if (req.path.rfind("/api/", 0) == 0) throw HttpError(404, "no API endpoint " + req.path);
      const Asset* a = find_asset(*assets, req.path);
      if (a == nullptr && (req.path == "/" || req.path == "/index.html")) {
        res.set_content(std::string(fallback_page()), "text/html; charset=utf-8");
        return;
      }
      if (a == nullptr) throw HttpError(404, "not found: " + req.path);
      res.set_header("Cache-Control", "no-cache");
      res.set_content(reinterpret_cast<const char*>(a->data), a->size, a->mime);
    }));
    // Bodies sent anywhere else are refused unread (cpp-httplib would read them whole first).
    const auto nowhere = [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader&) {
      const bool body_read = false;
      answer(req, res, body_read, [&] { throw HttpError(404, "no API endpoint " + req.method + " " + req.path); });
    };
    s.Post(".*", nowhere);
    s.Put(".*", nowhere);
    s.Delete(".*", guard([](const httplib::Request& req, httplib::Response&) -> void {
      throw HttpError(404, "no API endpoint DELETE " + req.path);
    }));

    s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) { return screen(req, res); });
    // Expect: 100-continue asks before sending the body: the same screening, and the size.
    s.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (screen(req, res) == httplib::Server::HandlerResponse::Handled) return res.status;
      bool too_large = true;
      const bool body_read = false;
      answer(req, res, body_read, [&] {
        check_length(req, res, options.max_body_bytes);
        too_large = false;
      });
      return too_large ? res.status : 100;
    });

    s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      std::string message = res.status == 413 ? "request body too large"
                            : res.status == 404 ? "not found: " + req.path
                            : res.status == 400 ? "bad request"
                                                : "HTTP error " + std::to_string(res.status);
      send_error(res, res.status, message);
    });
    s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
      send_error(res, 500, "internal error");
    });
    s.set_post_routing_handler([](const httplib::Request& req, httplib::Response& res) {
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Referrer-Policy", "no-referrer");  // the page's address holds the token
      if (req.path.rfind("/api/", 0) == 0) res.set_header("Cache-Control", "no-store");
    });
    if (options.log_requests)
      s.set_logger([](const httplib::Request& req, const httplib::Response& res) {
        std::fprintf(stderr, "%s\n", log_line(req.method, req.path, res.status).c_str());
      });
    // httplib's default also sets SO_REUSEPORT, which lets a second server bind the same port and
    // share its connections: a second `serve` on a busy port must fail instead.
    s.set_socket_options([](socket_t sock) {
      int yes = 1;
      setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof yes);
    });
    s.set_payload_max_length(options.max_body_bytes);  // a second line of defence: read_body checks first
  }
};

Server::Server(Cloud cloud, std::string name, ServerOptions options) {
  if (cloud.empty()) throw Error("serve: the cloud has no points");
  impl_ = std::make_unique<Impl>(std::move(cloud), std::move(name), std::move(options));
}

Server::~Server() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int Server::bind() {
  if (impl_->port >= 0) return impl_->port;
  const ServerOptions& o = impl_->options;
  if (o.port < 0 || o.port > 65535) throw Error("serve: --port=" + std::to_string(o.port) + " is outside [0, 65535]");
  int port = -1;
  if (o.port == 0) {
    port = impl_->http.bind_to_any_port(o.host);
  } else if (impl_->http.bind_to_port(o.host, o.port)) {
    port = o.port;
  }
  if (port <= 0)
    throw Error("serve: cannot listen on " + o.host + ":" + std::to_string(o.port) +
                " (address in use or not this computer's; try --port 0 for any free port)");
  impl_->port = port;
  impl_->access.port = port;
  return port;
}

bool Server::listen() {
  bind();
  if (impl_->stopped) impl_->http.close_listener();  // stopped before it was bound
  return impl_->http.listen_after_bind();
}

void Server::start() {
  bind();
  impl_->thread = std::thread([this] { listen(); });
  for (int i = 0; i < 500 && !impl_->http.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!impl_->http.is_running()) throw Error("serve: the server did not start");
}

void Server::stop() {
  impl_->stopped = true;
  impl_->http.close_listener();
}

int Server::port() const { return impl_->port; }

std::string Server::url() const {
  const std::string& h = impl_->options.host;
  const std::string host = h == "0.0.0.0" ? "127.0.0.1"
                           : h == "::"    ? "[::1]"
                           : h.find(':') != std::string::npos ? "[" + h + "]"
                                                              : h;
  const std::string& token = impl_->access.token;
  return "http://" + host + ":" + std::to_string(impl_->port) + "/" + (token.empty() ? "" : "?token=" + token);
}

const std::string& Server::token() const { return impl_->access.token; }

const Cloud& Server::cloud() const { return impl_->cloud; }

}  // namespace cloudcurves::server
