#include "server.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/version.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/export/feature_export.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/names.h>
#include <cloudcurves/project/projection.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <httplib.h>
#include <random>
#include <new>
#include <sstream>
#include <thread>

#include "access.h"
#include "cloud_opener.h"
#include "connection_guard.h"
#include "curve_store.h"
#include "feature_drawing.h"
#include "http_error.h"
#include "request_body.h"
#include "request_form.h"
#include "request_log.h"
#include "request_params.h"
#include "requests.h"
#include "served_cloud.h"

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

// A temporary folder for one upload (removed by the cloud job that reads it, or here on failure).
std::string upload_folder() {
  std::random_device seed;
  const std::filesystem::path base = std::filesystem::temp_directory_path();
  for (int attempt = 0; attempt < 16; ++attempt) {
    const std::filesystem::path dir = base / ("cloudcurves-upload-" + std::to_string(seed()) + std::to_string(seed()));
    std::error_code ec;
    if (std::filesystem::create_directory(dir, ec)) return dir.string();
  }
  throw HttpError(500, "cannot make a temporary folder for the upload in " + base.string());
}

// The upload's ?name=: a file name whose extension says the format (cloud_io.h's list).
std::string upload_name(const httplib::Request& req) {
  const std::string name = req.get_param_value("name");
  const bool plain = !name.empty() && name.size() <= 128 && name != "." && name != ".." &&
                     std::all_of(name.begin(), name.end(), [](unsigned char c) {
                       return std::isalnum(c) || c == '.' || c == '_' || c == '-' || c == ' ' || c == '(' || c == ')' || c == '+';
                     });
  if (!plain)
    throw HttpError(400, "name=\"" + name + "\": expected the file's name (1 to 128 of A-Z a-z 0-9 . _ - + ( ) and space), "
                         "whose extension gives the format");
  try {
    format_for_path(name);
  } catch (const Error& e) {
    throw HttpError(400, std::string("name: ") + e.what());
  }
  return name;
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  CurveLimits limits;
  FeatureBackendFactory feature_factory;
  mutable std::mutex served_mutex;
  std::shared_ptr<ServedCloud> served;       // the current cloud; see current()
  std::atomic<std::uint64_t> served_id{0};   // its id, for the screening of X-Cloud-Id
  std::atomic<std::uint64_t> next_cloud_id{1};
  IllustrationCache illustrations;
  const AssetTable* assets;
  GuardedHttpServer http;
  AccessPolicy access;
  std::atomic<int> port{-1};
  std::atomic<bool> stopped{false};
  std::thread thread;
  std::unique_ptr<CloudOpener> opener;  // last: its job ends before the rest goes

  Impl(Cloud c, std::string n, ServerOptions o)
      : options(std::move(o)),
        limits{options.max_curves, options.max_vertices, options.max_curve_nodes},
        feature_factory(options.features ? options.features : make_feature_backend()),
        assets(options.assets ? options.assets : &embedded_assets()),
        http(options.connections) {
    access.bind_host = options.host;
    if (options.require_token) {
      if (!options.token.empty() && !valid_token(options.token))
        throw Error("serve: the token must be 1 to 256 of A-Z a-z 0-9 . _ ~ -");
      access.token = options.token.empty() ? random_token() : options.token;
    }
    install(std::make_shared<ServedCloud>(std::move(c), std::move(n), next_cloud_id++, limits, feature_factory));
    opener = std::make_unique<CloudOpener>(
        [this](const std::string& path, const std::string& name, std::uint64_t id, const ProgressFn& progress,
               std::vector<std::string>& warnings) { return read_served(path, name, id, progress, warnings); },
        [this](std::shared_ptr<ServedCloud> cloud) { install(std::move(cloud)); });
    routes();
  }

  // The cloud a request works on, from its start to its end (another may be opened meanwhile).
  std::shared_ptr<ServedCloud> current() const {
    std::lock_guard<std::mutex> lock(served_mutex);
    return served;
  }

  // Makes `cloud` current: points, tree, context, curves, feature jobs and estimates at once. The
  // old cloud is freed by whoever drops it last (here, or a request still running on it).
  void install(std::shared_ptr<ServedCloud> cloud) {
    std::shared_ptr<ServedCloud> old;
    {
      std::lock_guard<std::mutex> lock(served_mutex);
      old = std::move(served);
      served = std::move(cloud);
      served_id = served->id;
    }
  }

  // A cloud job's work: read the file as the CLI does and build the cloud to serve. Messages name
  // `name` (an upload's temporary path is not the user's).
  std::shared_ptr<ServedCloud> read_served(const std::string& path, const std::string& name, std::uint64_t id,
                                           const ProgressFn& progress, std::vector<std::string>& warnings) {
    const auto named = [&](std::string message) {
      for (std::size_t at = message.find(path); at != std::string::npos; at = message.find(path, at + name.size()))
        message.replace(at, path.size(), name);
      return message;
    };
    try {
      ReadOptions read = options.read;
      read.progress = progress;
      ReadResult result = read_cloud(path, read);  // throws for no points (naming NaN ones)
      for (const std::string& w : result.report.warnings) warnings.push_back(named(w));
      return std::make_shared<ServedCloud>(std::move(result.cloud), name, id, limits, feature_factory, progress);
    } catch (const Error& e) {
      throw Error(named(e.what()));
    }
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
      check_form(req, req.path == "/api/cloud/upload" ? "application/octet-stream" : "application/json");
      check_cloud_id(req);
      refused = false;
    });
    return refused ? httplib::Server::HandlerResponse::Handled : httplib::Server::HandlerResponse::Unhandled;
  }

  // A page states the cloud it was loaded for (X-Cloud-Id, GET /api/info's cloud_id); once
  // another cloud is open, its requests get 409 instead of acting on the new one (an old tab would
  // otherwise put its curves onto it). /api/info and /api/cloud/ answer whatever the page holds.
  void check_cloud_id(const httplib::Request& req) const {
    if (!req.has_header("X-Cloud-Id") || req.path == "/api/info" || req.path.rfind("/api/cloud/", 0) == 0) return;
    const std::string sent = req.get_header_value("X-Cloud-Id");
    if (sent != std::to_string(served_id.load()))
      throw HttpError(409, "the server has opened another cloud since this page loaded it (cloud_id " + sent +
                               ", now " + std::to_string(served_id.load()) + "): reload the page");
  }

  nlohmann::json info() const {
    const std::shared_ptr<ServedCloud> c = current();
    const Cloud& cloud = c->cloud();
    const Box3d box = bounding_box(cloud);
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& f : cloud.fields) fields.push_back(f.name);
    return {{"name", c->name},
            {"cloud_id", c->id},
            {"points", cloud.size()},
            {"origin", app::vec3_json(cloud.origin)},
            {"bbox", {{"min", app::vec3_json(box.min)}, {"max", app::vec3_json(box.max)}}},
            {"spacing", c->context().spacing()},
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
              {"max_rays", options.max_rays},
              {"max_upload_bytes", options.max_upload_bytes}}},
            {"features", {{"available", c->features() != nullptr}}},
            {"version", kVersion}};
  }

  static FeatureJobs& features_or_501(const ServedCloud& c) {
    if (!c.features())
      throw HttpError(501, "feature lines are not available in this server (no feature backend)");
    return *c.features();
  }

  // The latest finished feature job of `c`, or 409.
  static JobSnapshot latest_or_409(const ServedCloud& c) {
    JobSnapshot latest;
    if (!features_or_501(c).latest_done(latest) || !latest.result) throw HttpError(409, "no finished feature job yet");
    return latest;
  }

  void export_curves(const httplib::Request& req, httplib::Response& res) {
    const std::shared_ptr<ServedCloud> c = current();
    const Cloud& cloud = c->cloud();
    FeatureJobs* features = c->features();
    const std::string format = req.has_param("format") ? req.get_param_value("format") : "obj";
    if (format != "obj" && format != "ply" && format != "json" && format != "svg" && format != "dxf")
      throw HttpError(400, "format=\"" + format + "\": expected obj, ply, json, svg or dxf");
    std::vector<ExportedCurve> list = c->curves().exported(split_ids(req.get_param_value("ids")));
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
    eo.json_extra = nlohmann::json{{"cloud", c->name}}.dump();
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

  // POST /api/cloud/upload?name=FILE: the body (the file's bytes) goes to a temporary file as it
  // arrives, within max_upload_bytes, and a cloud job reads it from there.
  void upload(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader, bool& body_read) {
    const std::string name = upload_name(req);
    const auto too_large = [&] {
      GuardedHttpServer::close_after_response(res);
      return HttpError(413, name + ": larger than the upload limit of " + std::to_string(options.max_upload_bytes) +
                                " bytes (serve --max-upload-mb)");
    };
    // request_form.cpp has checked that a Content-Length is a number.
    if (req.has_header("Content-Length") && req.get_header_value<std::uint64_t>("Content-Length") > options.max_upload_bytes)
      throw too_large();
    const std::string folder = upload_folder();
    const std::string path = (std::filesystem::path(folder) / name).string();
    std::size_t bytes = 0;
    bool over = false, unwritable = false;
    bool read = false;
    {
      std::ofstream out(path, std::ios::binary);
      unwritable = !out;
      read = !unwritable && reader([&](const char* data, std::size_t size) {
        if (size > options.max_upload_bytes - bytes) {
          over = true;
          return false;
        }
        out.write(data, static_cast<std::streamsize>(size));
        bytes += size;
        if (!out) unwritable = true;
        return !unwritable;
      });
      if (read) out.close();
      if (read && !out) unwritable = true;
    }
    body_read = read && !unwritable;
    if (!body_read) {
      std::error_code ec;
      std::filesystem::remove_all(folder, ec);
      GuardedHttpServer::close_after_response(res);
      if (over) throw too_large();
      if (unwritable) throw HttpError(507, name + ": cannot store the upload in " + folder + " (disk full?)");
      throw HttpError(400, name + ": the upload was cut short after " + std::to_string(bytes) + " bytes");
    }
    const std::uint64_t id = opener->start(path, name, next_cloud_id++, folder);
    send_json(res, {{"job", id}, {"url", "/api/cloud/jobs/" + std::to_string(id)}, {"bytes", bytes}}, 202);
  }

  void routes() {
    httplib::Server& s = http;
    s.Get("/api/info", guard([this](const httplib::Request&, httplib::Response& res) { send_json(res, info()); }));

    s.Get("/api/points", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const Cloud& cloud = c->cloud();
      const auto idx = decimate(cloud.size(), size_param(req, "max", cloud.size(), 1u << 30));
      std::string bytes(idx.size() * 12, '\0');
      float* out = reinterpret_cast<float*>(bytes.data());
      for (std::size_t j = 0; j < idx.size(); ++j) std::memcpy(out + 3 * j, cloud.points[idx[j]].data(), 12);
      res.set_header("X-Point-Count", std::to_string(idx.size()));
      res.set_header("X-Total-Points", std::to_string(cloud.size()));
      res.set_header("X-Cloud-Id", std::to_string(c->id));
      res.set_content(bytes, "application/octet-stream");
    }));

    s.Get("/api/colours", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const Cloud& cloud = c->cloud();
      if (!cloud.has_colours()) throw HttpError(404, "the cloud has no colours");
      const auto idx = decimate(cloud.size(), size_param(req, "max", cloud.size(), 1u << 30));
      std::string bytes(idx.size() * 3, '\0');
      for (std::size_t j = 0; j < idx.size(); ++j) {
        const Rgb8 col = cloud.colours[idx[j]];
        bytes[3 * j] = static_cast<char>(col.r);
        bytes[3 * j + 1] = static_cast<char>(col.g);
        bytes[3 * j + 2] = static_cast<char>(col.b);
      }
      res.set_content(bytes, "application/octet-stream");
    }));

    s.Get("/api/field", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const Cloud& cloud = c->cloud();
      const std::string field_name = req.get_param_value("name");
      const ScalarField* f = cloud.field(field_name);
      // "curvature": the feature curvature of the last feature extraction, unless the cloud has a
      // field of that name.
      std::shared_ptr<const std::vector<float>> kappa;
      if (f == nullptr && field_name == "curvature" && c->features()) {
        kappa = c->features()->curvature();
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
      const std::shared_ptr<ServedCloud> c = current();
      const Cloud& cloud = c->cloud();
      const ProjectRequest request = parse_project_request(in, options.max_rays);
      ProjectionOptions po;
      po.method = request.method;
      std::vector<Ray> local;
      local.reserve(request.rays.size());
      for (const Ray& r : request.rays) local.push_back(world_to_local(r, cloud.origin));
      const std::vector<ProjectionResult> results = project_points(c->context(), local, po);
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

    s.Get("/api/curves", guard([this](const httplib::Request&, httplib::Response& res) {
      send_json(res, current()->curves().list());
    }));
    s.Post("/api/curves", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      CurveStore& curves = current()->curves();
      send_json(res, curves.create(curves.parse(in, in.root(), "")), 201);
    }));
    const std::string id_pattern = "/api/curves/([A-Za-z0-9_.-]{1,64})";
    s.Get(id_pattern, guard([this](const httplib::Request& req, httplib::Response& res) {
      send_json(res, current()->curves().get(req.matches[1]));
    }));
    s.Put(id_pattern, with_json([this](const httplib::Request& req, httplib::Response& res, const app::JsonInput& in) {
      const std::shared_ptr<ServedCloud> c = current();
      send_json(res, c->curves().update(req.matches[1], c->curves().parse(in, in.root(), "")));
    }));
    s.Delete(id_pattern, guard([this](const httplib::Request& req, httplib::Response& res) {
      current()->curves().remove(req.matches[1]);
      send_json(res, {{"deleted", std::string(req.matches[1])}});
    }));
    s.Post(id_pattern + "/mirror", with_json([this](const httplib::Request& req, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, current()->curves().mirror(req.matches[1], parse_mirror_request(in)), 201);
    }));

    s.Get("/api/design", guard([this](const httplib::Request&, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      nlohmann::json d = c->curves().design();
      d["cloud"] = c->name;
      send_json(res, d);
    }));
    s.Put("/api/design", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      send_json(res, current()->curves().replace_all(parse_design_request(in, options.max_vertices)));
    }));

    s.Get("/api/export", guard([this](const httplib::Request& req, httplib::Response& res) { export_curves(req, res); }));

    s.Get("/api/features", guard([this](const httplib::Request&, httplib::Response& res) {
      FeatureJobs& features = features_or_501(*current());
      nlohmann::json j = {{"available", true}, {"defaults", params_json(FeatureParams{})}};
      JobSnapshot latest;
      if (features.latest_done(latest)) j["latest"] = latest.id;
      send_json(res, j);
    }));
    s.Post("/api/features", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      const std::shared_ptr<ServedCloud> c = current();
      FeatureJobs& features = features_or_501(*c);
      const FeatureParams params = parse_feature_params(in, c->context().spacing());
      const std::uint64_t id = features.start(params);
      send_json(res, {{"job", id}, {"url", "/api/features/jobs/" + std::to_string(id)}}, 202);
    }));
    s.Get("/api/features/jobs/([0-9]{1,18})", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      JobSnapshot snap;
      if (!features_or_501(*c).snapshot(std::stoull(req.matches[1]), snap))
        throw HttpError(404, "no feature job " + std::string(req.matches[1]));
      send_json(res, job_json(snap, c->cloud().origin));
    }));
    // The latest finished job's lines as `cloudcurves features` writes lines.json: the same
    // document, parameters included, for the same parameters.
    s.Get("/api/features/lines.json", guard([this](const httplib::Request&, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const JobSnapshot latest = latest_or_409(*c);
      FeatureParameters parameters = latest.result->parameters;
      parameters.cloud = c->name;
      res.set_header("Content-Disposition", "attachment; filename=\"lines.json\"");
      res.set_content(feature_lines_json(c->cloud(), latest.result->lines, &parameters), kJson);
    }));
    // And as its --dxf writes lines.dxf.
    s.Get("/api/features/lines.dxf", guard([this](const httplib::Request&, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const JobSnapshot latest = latest_or_409(*c);
      if (listed_lines(latest.result->lines).empty()) throw HttpError(409, "the latest feature job found no lines");
      res.set_header("Content-Disposition", "attachment; filename=\"lines.dxf\"");
      res.set_content(feature_lines_dxf(c->cloud(), latest.result->lines), "application/dxf");
    }));
    // And drawn as its illustration.svg (views, style, scale bar); path VIEW-lineK is the job's lines[K].
    s.Get("/api/features/illustration.svg", guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::shared_ptr<ServedCloud> c = current();
      const IllustrationOptions query = illustration_query(req);
      const JobSnapshot latest = latest_or_409(*c);
      const std::vector<FeatureLine> lines = listed_lines(latest.result->lines);
      const std::string key = std::to_string(c->id) + "/" + std::to_string(latest.id) + "?" +
                              req.get_param_value("views") + "&" + req.get_param_value("style") + "&" +
                              query.unit + "&" + std::to_string(query.scale);
      const std::string svg = illustrations.draw(key, c->cloud(), c->context().spacing(), lines, query);
      res.set_header("X-Feature-Job", std::to_string(latest.id));
      res.set_header("X-Feature-Lines", std::to_string(lines.size()));
      res.set_header("Content-Disposition", "attachment; filename=\"illustration.svg\"");
      res.set_content(svg, "image/svg+xml");
    }));
    s.Delete("/api/features/jobs/([0-9]{1,18})", guard([this](const httplib::Request& req, httplib::Response& res) {
      if (!features_or_501(*current()).cancel(std::stoull(req.matches[1])))
        throw HttpError(404, "no feature job " + std::string(req.matches[1]));
      send_json(res, {{"cancelled", std::stoull(req.matches[1])}});
    }));

    // Another cloud, without a restart: a path on this computer, or the file's bytes. Either
    // starts a cloud job (cloud_opener.h); the page polls it.
    s.Post("/api/cloud/open", with_json([this](const httplib::Request&, httplib::Response& res, const app::JsonInput& in) {
      in.allow_members(in.root(), "", {"path"});
      const std::string& path = in.string(in.member(in.root(), "", "path"), "/path");
      if (path.empty()) in.fail("/path", "expected the path of a cloud file on the server's computer");
      try {
        format_for_path(path);
      } catch (const Error& e) {
        throw HttpError(400, e.what(), "/path");
      }
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec))
        throw HttpError(404, path + ": no such file on the server's computer", "/path");
      const std::string shown = std::filesystem::path(path).filename().string();
      const std::uint64_t id = opener->start(path, shown, next_cloud_id++, "");
      send_json(res, {{"job", id}, {"url", "/api/cloud/jobs/" + std::to_string(id)}}, 202);
    }));
    s.Post("/api/cloud/upload", [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
      bool body_read = false;
      answer(req, res, body_read, [&] { upload(req, res, reader, body_read); });
    });
    s.Get("/api/cloud/jobs/([0-9]{1,18})", guard([this](const httplib::Request& req, httplib::Response& res) {
      CloudJobSnapshot job;
      if (!opener->snapshot(std::stoull(req.matches[1]), job))
        throw HttpError(404, "no cloud job " + std::string(req.matches[1]));
      nlohmann::json j = {{"id", job.id},         {"state", job.state},    {"stage", job.stage},
                          {"progress", job.progress}, {"name", job.name},  {"seconds", job.seconds},
                          {"warnings", job.warnings}};
      if (!job.error.empty()) j["error"] = job.error;
      if (job.state == "done") {
        j["cloud_id"] = job.cloud_id;
        j["points"] = job.points;
      }
      send_json(res, j);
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
        check_length(req, res, req.path == "/api/cloud/upload" ? options.max_upload_bytes : options.max_body_bytes);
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
    // A second line of defence: read_body and upload() check first, each with its own limit.
    s.set_payload_max_length(std::max(options.max_body_bytes, options.max_upload_bytes));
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

std::shared_ptr<const Cloud> Server::cloud() const {
  const std::shared_ptr<ServedCloud> c = impl_->current();
  return std::shared_ptr<const Cloud>(c, &c->cloud());
}

std::size_t Server::load_design(const std::string& design_json, const std::string& source) {
  try {
    app::JsonInput in = app::JsonInput::from_text(design_json, source);
    in.refuse_unknown_members();
    const nlohmann::json drawn = impl_->current()->curves().replace_all(parse_design_request(in, impl_->options.max_vertices));
    return drawn["curves"].size();
  } catch (const app::JsonError&) {
    throw;  // names the source and the pointer already
  } catch (const HttpError& e) {
    throw Error(source + (e.pointer().empty() ? "" : ": " + e.pointer()) + ": " + e.what());
  }
}

}  // namespace cloudcurves::server
