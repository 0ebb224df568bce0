#include "curve_store.h"

#include <algorithm>
#include <chrono>

#include "http_error.h"
#include "requests.h"

namespace cloudcurves::server {

namespace {

nlohmann::json points_json(const std::vector<Vec3d>& points) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : points) a.push_back(app::vec3_json(p));
  return a;
}

}  // namespace

CurveStore::CurveStore(const ProjectionContext& context, const CurveLimits& limits)
    : context_(context), limits_(limits) {}

CurveSpec CurveStore::parse(const app::JsonInput& in, const nlohmann::json& j, const std::string& where) const {
  return parse_curve_spec(in, j, where, limits_.max_vertices);
}

CurveStore::Drawn CurveStore::draw(const CurveSpec& spec, std::uint64_t revision, IncrementalDrawer& drawer) const {
  const auto start = std::chrono::steady_clock::now();
  const Vec3d origin = context_.cloud().origin;
  DrawOptions options;
  options.mode = spec.mode;
  options.gamma = spec.gamma;
  options.degree = spec.degree;
  options.projection.method = spec.method;
  options.max_nodes = limits_.max_nodes;
  options.closed = spec.closed;

  // Where each design vertex lands (the handles the designer drags).
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < spec.vertices.size(); ++i) rays.push_back({spec.vertices[i] - origin, spec.directions[i]});
  IncrementalDrawer::Redraw redraw = drawer.begin();
  std::vector<ProjectionResult> handles;
  try {
    handles = redraw.project(rays, options.projection);
  } catch (const Error& e) {
    throw HttpError(422, e.what(), "/directions");
  }

  Drawn out;
  nlohmann::json& j = out.json;
  j["id"] = spec.id;
  j["revision"] = revision;
  j["mode"] = to_string(spec.mode);
  j["gamma"] = spec.gamma;
  j["degree"] = spec.degree;
  j["method"] = to_string(spec.method);
  j["closed"] = spec.closed;
  j["name"] = spec.name.empty() ? spec.id : spec.name;
  j["hidden"] = spec.hidden;
  j["vertices"] = points_json(spec.vertices);
  j["directions"] = points_json(spec.directions);
  nlohmann::json hj = nlohmann::json::array();
  for (const auto& h : handles)
    hj.push_back(h.status == ProjectionStatus::miss ? nlohmann::json(nullptr) : app::vec3_json(h.point + origin));
  j["handles"] = std::move(hj);

  const std::size_t needed = spec.closed ? 3 : 2;
  if (spec.vertices.size() < needed) {
    j["status"] = "incomplete";
    j["message"] = spec.closed ? "a closed curve needs at least 3 vertices" : "a curve needs at least 2 vertices";
    j["missed"] = 0;
    j["gaps"] = nlohmann::json::array();
    j["capped"] = false;
  } else {
    DrawnCurve drawn;
    try {
      drawn = redraw.draw(design_from_rays(rays), options);
    } catch (const Error& e) {
      throw HttpError(422, e.what(), "/vertices");
    }
    out.curve = exported_curve(drawn, origin, spec.id);
    j["status"] = out.curve.status;
    j["message"] = drawn.status == CurveStatus::failed ? "the curve misses the cloud (fewer than 2 nodes hit it)"
                   : drawn.status == CurveStatus::partial
                       ? std::to_string(drawn.missed) + " node(s) missed the cloud and were dropped"
                       : "";
    j["missed"] = drawn.missed;
    j["gaps"] = drawn.gaps;
    j["capped"] = drawn.capped;
    if (out.curve.points.size() < 2) out.curve = ExportedCurve{};  // nothing to export
  }
  const std::vector<Vec3d>& points = out.curve.points;
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  j["length"] = length;
  j["points"] = points_json(points);
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  drawer.keep(std::move(redraw));
  return out;
}

nlohmann::json CurveStore::create(CurveSpec spec) {
  if (!spec.id.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (curves_.count(spec.id)) throw HttpError(409, "curve \"" + spec.id + "\" exists", "/id");
  }
  const std::uint64_t revision = next_revision_++;
  auto drawer = std::make_shared<IncrementalDrawer>(context_);
  Drawn drawn = draw(spec, revision, *drawer);  // outside the lock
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
  if (spec.name.empty()) drawn.json["name"] = spec.id;
  drawn.curve.id = spec.id;
  Entry& e = curves_[spec.id];
  e.spec = std::move(spec);
  e.revision = revision;
  e.order = next_order_++;
  e.drawn = std::move(drawn);
  e.drawer = std::move(drawer);
  return e.drawn.json;
}

nlohmann::json CurveStore::update(const std::string& id, CurveSpec spec) {
  if (!spec.id.empty() && spec.id != id) throw HttpError(400, "body id \"" + spec.id + "\" differs from the URL's", "/id");
  spec.id = id;
  std::shared_ptr<IncrementalDrawer> drawer;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = curves_.find(id);
    if (it == curves_.end()) throw HttpError(404, "no curve \"" + id + "\"");
    drawer = it->second.drawer;
  }
  const std::uint64_t revision = next_revision_++;
  Drawn drawn = draw(spec, revision, *drawer);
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

nlohmann::json CurveStore::mirror(const std::string& id, const MirrorPlane& plane) {
  CurveSpec spec;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = curves_.find(id);
    if (it == curves_.end()) throw HttpError(404, "no curve \"" + id + "\"");
    spec = it->second.spec;
  }
  const Vec3d& n = plane.normal;  // unit
  for (Vec3d& v : spec.vertices) v -= 2 * (v - plane.point).dot(n) * n;
  for (Vec3d& d : spec.directions) d -= 2 * d.dot(n) * n;
  // Characters, not bytes: the name keeps its last whole character within 64 with the suffix.
  const std::string suffix = " (mirrored)";
  std::string name = spec.name.empty() ? spec.id : spec.name;
  while (!valid_curve_name(name + suffix)) {
    std::size_t cut = name.size() - 1;
    while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xc0) == 0x80) --cut;
    name.resize(cut);
  }
  spec.name = name + suffix;
  spec.id.clear();
  return create(std::move(spec));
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
                 {"mode", to_string(s.mode)},
                 {"gamma", s.gamma},
                 {"degree", s.degree},
                 {"method", to_string(s.method)},
                 {"closed", s.closed},
                 {"name", s.name.empty() ? s.id : s.name},
                 {"hidden", s.hidden}});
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
  // A curve that keeps its id keeps its drawer (and so its projections: a design loaded again, or
  // one edit undone, redraws quickly).
  std::vector<std::shared_ptr<IncrementalDrawer>> drawers(specs.size());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < specs.size(); ++i)
      if (const auto it = curves_.find(specs[i].id); !specs[i].id.empty() && it != curves_.end())
        drawers[i] = it->second.drawer;
  }
  std::vector<Drawn> drawn;
  std::vector<std::uint64_t> revisions;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    revisions.push_back(next_revision_++);
    if (!drawers[i]) drawers[i] = std::make_shared<IncrementalDrawer>(context_);
    try {
      drawn.push_back(draw(specs[i], revisions.back(), *drawers[i]));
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
    if (s.name.empty()) drawn[i].json["name"] = s.id;
    drawn[i].curve.id = s.id;
    Entry& e = curves_[s.id];
    e.spec = std::move(s);
    e.revision = revisions[i];
    e.order = next_order_++;
    e.drawn = std::move(drawn[i]);
    e.drawer = std::move(drawers[i]);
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
