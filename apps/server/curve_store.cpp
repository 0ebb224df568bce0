#include "curve_store.h"

#include <algorithm>
#include <chrono>
#include <regex>

#include "http_error.h"
#include "requests.h"

namespace cloudcurves::server {

namespace {

nlohmann::json points_json(const std::vector<Vec3d>& points) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : points) a.push_back(app::vec3_json(p));
  return a;
}

const char* method_name(ProjectionMethod m) { return m == ProjectionMethod::paper ? "paper" : "robust"; }

}  // namespace

CurveStore::CurveStore(const ProjectionContext& context, const CurveLimits& limits)
    : context_(context), limits_(limits) {}

bool CurveStore::valid_id(const std::string& id) {
  static const std::regex pattern("[A-Za-z0-9_.-]{1,64}");
  return std::regex_match(id, pattern);
}

CurveSpec CurveStore::parse(const app::JsonInput& in, const nlohmann::json& j, const std::string& where) const {
  if (!j.is_object()) in.fail(where, "expected an object");
  // A curve may be empty while the designer places its first vertex.
  nlohmann::json item = j;
  item.erase("id");
  if (!item.contains("pixels") && !item.contains("vertices")) item["vertices"] = nlohmann::json::array();
  if (!item.contains("pixels") && !item.contains("directions") && !item.contains("direction"))
    item["directions"] = nlohmann::json::array();
  app::DesignEntry entry;
  if (item.contains("pixels")) {
    // {"camera", "pixels"}: the camera sits beside the pixels (a DESIGN.json has it at the top).
    if (!j.contains("camera")) in.fail(where + "/pixels", "pixels need a \"camera\" beside them");
    const app::Camera camera = app::parse_camera(in, j["camera"], where + "/camera");
    entry.polyline = design_from_rays(app::rays_from_pixels(in, camera, item["pixels"], where + "/pixels"));
  } else {
    entry = app::parse_polyline(in, item, where, nullptr, 0);
  }
  if (j.contains("id")) entry.id = in.string(j["id"], where + "/id");
  CurveSpec spec;
  spec.id = entry.id;
  if (!spec.id.empty() && !valid_id(spec.id)) in.fail(where + "/id", "expected 1 to 64 of A-Z a-z 0-9 _ . -");
  spec.vertices = std::move(entry.polyline.vertices);
  spec.directions = std::move(entry.polyline.directions);
  if (spec.directions.size() == 1) spec.directions.resize(spec.vertices.size(), spec.directions[0]);
  if (spec.vertices.size() > limits_.max_vertices)
    in.fail(where + "/vertices", std::to_string(spec.vertices.size()) + " vertices; at most " +
                                     std::to_string(limits_.max_vertices) + " per curve");
  if (j.contains("mode")) {
    try {
      spec.mode = app::parse_mode_name(in.string(j["mode"], where + "/mode"));
    } catch (const app::JsonError&) {
      throw;
    } catch (const Error& e) {
      in.fail(where + "/mode", e.what());
    }
  }
  if (j.contains("gamma")) {
    spec.gamma = in.number(j["gamma"], where + "/gamma");
    if (!(spec.gamma >= 0 && spec.gamma <= 1)) in.fail(where + "/gamma", "outside [0, 1]");
  }
  if (j.contains("degree")) spec.degree = static_cast<int>(in.integer(j["degree"], where + "/degree", 1, 15));
  if (j.contains("method")) {
    const std::string& m = in.string(j["method"], where + "/method");
    if (m != "paper" && m != "robust") in.fail(where + "/method", "expected \"paper\" or \"robust\"");
    spec.method = m == "paper" ? ProjectionMethod::paper : ProjectionMethod::robust;
  }
  return spec;
}

CurveStore::Drawn CurveStore::draw(const CurveSpec& spec, std::uint64_t revision) const {
  const auto start = std::chrono::steady_clock::now();
  const Vec3d origin = context_.cloud().origin;
  DrawOptions options;
  options.mode = spec.mode;
  options.gamma = spec.gamma;
  options.degree = spec.degree;
  options.projection.method = spec.method;
  options.max_nodes = limits_.max_nodes;

  // Where each design vertex lands (the handles the designer drags).
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < spec.vertices.size(); ++i) rays.push_back({spec.vertices[i] - origin, spec.directions[i]});
  std::vector<ProjectionResult> handles;
  try {
    handles = project_points(context_, rays, options.projection);
  } catch (const Error& e) {
    throw HttpError(422, e.what(), "/directions");
  }

  Drawn out;
  nlohmann::json& j = out.json;
  j["id"] = spec.id;
  j["revision"] = revision;
  j["mode"] = app::mode_name(spec.mode);
  j["gamma"] = spec.gamma;
  j["degree"] = spec.degree;
  j["method"] = method_name(spec.method);
  j["vertices"] = points_json(spec.vertices);
  j["directions"] = points_json(spec.directions);
  nlohmann::json hj = nlohmann::json::array();
  for (const auto& h : handles)
    hj.push_back(h.status == ProjectionStatus::miss ? nlohmann::json(nullptr) : app::vec3_json(h.point + origin));
  j["handles"] = std::move(hj);

  std::vector<Vec3d> points;
  if (spec.vertices.size() < 2) {
    j["status"] = "incomplete";
    j["message"] = "a curve needs at least 2 vertices";
    j["missed"] = 0;
    j["gaps"] = nlohmann::json::array();
    j["capped"] = false;
  } else {
    DesignPolyline design;
    for (const Ray& r : rays) {
      design.vertices.push_back(r.origin);
      design.directions.push_back(r.direction);
    }
    DrawnCurve drawn;
    try {
      drawn = draw_curve(context_, design, options);
    } catch (const Error& e) {
      throw HttpError(422, e.what(), "/vertices");
    }
    for (const auto& p : drawn.points) points.push_back(p + origin);
    j["status"] = to_string(drawn.status);
    j["message"] = drawn.status == CurveStatus::failed ? "the curve misses the cloud (fewer than 2 nodes hit it)"
                   : drawn.status == CurveStatus::partial
                       ? std::to_string(drawn.missed) + " node(s) missed the cloud and were dropped"
                       : "";
    j["missed"] = drawn.missed;
    j["gaps"] = drawn.gaps;
    j["capped"] = drawn.capped;
    if (points.size() >= 2) {
      out.curve.id = spec.id;
      out.curve.status = to_string(drawn.status);
      out.curve.points = points;
      out.curve.spline = drawn.spline;
      for (auto& c : out.curve.spline.control) c += origin;
    }
  }
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  j["length"] = length;
  j["points"] = points_json(points);
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

nlohmann::json CurveStore::create(CurveSpec spec) {
  if (!spec.id.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (curves_.count(spec.id)) throw HttpError(409, "curve \"" + spec.id + "\" exists", "/id");
  }
  const std::uint64_t revision = next_revision_++;
  Drawn drawn = draw(spec, revision);  // outside the lock
  std::lock_guard<std::mutex> lock(mutex_);
  if (curves_.size() >= limits_.max_curves)
    throw HttpError(413, "at most " + std::to_string(limits_.max_curves) + " curves");
  if (spec.id.empty()) {
    do spec.id = "c" + std::to_string(next_name_++);
    while (curves_.count(spec.id));
  } else if (curves_.count(spec.id)) {
    throw HttpError(409, "curve \"" + spec.id + "\" exists", "/id");
  }
  drawn.json["id"] = spec.id;
  drawn.curve.id = spec.id;
  Entry& e = curves_[spec.id];
  e.spec = std::move(spec);
  e.revision = revision;
  e.order = next_order_++;
  e.drawn = std::move(drawn);
  return e.drawn.json;
}

nlohmann::json CurveStore::update(const std::string& id, CurveSpec spec) {
  if (!spec.id.empty() && spec.id != id) throw HttpError(400, "body id \"" + spec.id + "\" differs from the URL's", "/id");
  spec.id = id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!curves_.count(id)) throw HttpError(404, "no curve \"" + id + "\"");
  }
  const std::uint64_t revision = next_revision_++;
  Drawn drawn = draw(spec, revision);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = curves_.find(id);
  if (it == curves_.end()) throw HttpError(404, "no curve \"" + id + "\" (deleted meanwhile)");
  if (revision > it->second.revision) {  // else a later request already landed: keep it
    it->second.spec = std::move(spec);
    it->second.revision = revision;
    it->second.drawn = std::move(drawn);
  }
  return it->second.drawn.json;
}

void CurveStore::remove(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (curves_.erase(id) == 0) throw HttpError(404, "no curve \"" + id + "\"");
}

nlohmann::json CurveStore::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = curves_.find(id);
  if (it == curves_.end()) throw HttpError(404, "no curve \"" + id + "\"");
  return it->second.drawn.json;
}

std::vector<const CurveStore::Entry*> CurveStore::ordered() const {
  std::vector<const Entry*> list;
  for (const auto& kv : curves_) list.push_back(&kv.second);
  std::sort(list.begin(), list.end(), [](const Entry* a, const Entry* b) { return a->order < b->order; });
  return list;
}

nlohmann::json CurveStore::list() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json a = nlohmann::json::array();
  for (const Entry* e : ordered()) a.push_back(e->drawn.json);
  return {{"curves", std::move(a)}};
}

nlohmann::json CurveStore::design() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json a = nlohmann::json::array();
  for (const Entry* e : ordered()) {
    const CurveSpec& s = e->spec;
    a.push_back({{"id", s.id},
                 {"vertices", points_json(s.vertices)},
                 {"directions", points_json(s.directions)},
                 {"mode", app::mode_name(s.mode)},
                 {"gamma", s.gamma},
                 {"degree", s.degree},
                 {"method", method_name(s.method)}});
  }
  return {{"polylines", std::move(a)}};
}

nlohmann::json CurveStore::replace_all(std::vector<CurveSpec> specs) {
  if (specs.size() > limits_.max_curves)
    throw HttpError(413, "at most " + std::to_string(limits_.max_curves) + " curves", "/polylines");
  for (std::size_t i = 0; i < specs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (!specs[i].id.empty() && specs[i].id == specs[k].id)
        throw HttpError(400, "two polylines named \"" + specs[i].id + "\"", "/polylines/" + std::to_string(i) + "/id");
  std::vector<Drawn> drawn;
  std::vector<std::uint64_t> revisions;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    revisions.push_back(next_revision_++);
    try {
      drawn.push_back(draw(specs[i], revisions.back()));
    } catch (const HttpError& e) {
      throw HttpError(e.status(), e.what(), "/polylines/" + std::to_string(i) + e.pointer());
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  curves_.clear();
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t i = 0; i < specs.size(); ++i) {
    CurveSpec& s = specs[i];
    if (s.id.empty()) {
      do s.id = "c" + std::to_string(next_name_++);
      while (std::any_of(specs.begin(), specs.end(), [&](const CurveSpec& o) { return &o != &s && o.id == s.id; }) ||
             curves_.count(s.id));
    }
    drawn[i].json["id"] = s.id;
    drawn[i].curve.id = s.id;
    Entry& e = curves_[s.id];
    e.spec = std::move(s);
    e.revision = revisions[i];
    e.order = next_order_++;
    e.drawn = std::move(drawn[i]);
    a.push_back(e.drawn.json);
  }
  return {{"curves", std::move(a)}};
}

std::vector<ExportedCurve> CurveStore::exported(const std::vector<std::string>& ids) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ExportedCurve> out;
  for (const std::string& id : ids)
    if (!curves_.count(id)) throw HttpError(404, "no curve \"" + id + "\"", "");
  for (const Entry* e : ordered()) {
    if (!ids.empty() && std::find(ids.begin(), ids.end(), e->spec.id) == ids.end()) continue;
    if (e->drawn.curve.points.size() >= 2) out.push_back(e->drawn.curve);
  }
  return out;
}

}  // namespace cloudcurves::server
