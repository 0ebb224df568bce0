#include "request_params.h"

#include <cloudcurves/names.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "http_error.h"
#include "requests.h"

namespace cloudcurves::server {

namespace {

// Ranges of the feature parameters: the values that can give a result worth drawing. The library
// takes wider ones for some (it checks only what keeps it safe).
const app::Interval kSigmaFactor{0.01, 100};
// Lines are grown by links of up to 4 slabs, so thin slabs make links shorter than the points are
// apart and the lines break up: on the 200k-point stone sample 349 ridge lines at 0.5 spacings,
// 111 at 0.4, 2 at 0.3, none at 0.25. 0.5 is also the finest the panel offers; 100 the library's.
const app::Interval kSliceSpacings{0.5, 100};
const app::Interval kAngleDeg{0, 180, false, true};
// A line longer than 1000 spacings spans a million-point scan from side to side: a larger minimum
// length removes every line.
const app::Interval kMinLengthSpacings{0, 1000};
// No radius of curvature under a tenth of the point spacing can be estimated from the points, so a
// threshold above 10 / spacing keeps nothing.
constexpr double kMaxSigmaSpacings = 10;

ProjectionMethod parse_method(const app::JsonInput& in, const nlohmann::json& j, const std::string& where) {
  const std::string& m = in.string(j, where);
  if (m != "paper" && m != "robust") in.fail(where, "expected \"paper\" or \"robust\"");
  return m == "paper" ? ProjectionMethod::paper : ProjectionMethod::robust;
}

}  // namespace

bool valid_curve_id(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
  });
}

CurveSpec parse_curve_spec(const app::JsonInput& in, const nlohmann::json& j, const std::string& where,
                           std::size_t max_vertices, const nlohmann::json* design_camera) {
  if (!j.is_object()) in.fail(where, "expected an object");
  in.allow_members(j, where, {"id", "vertices", "directions", "direction", "camera", "pixels", "mode", "gamma", "degree",
                              "method", "closed", "name", "hidden"});
  const bool pixels = j.contains("pixels");
  if (pixels && (j.contains("vertices") || j.contains("directions") || j.contains("direction")))
    in.fail(where + "/pixels", "give pixels (with a camera) or vertices with directions, not both");
  if (j.contains("direction") && j.contains("directions"))
    in.fail(where + "/direction", "give direction or directions, not both");
  if (j.contains("camera") && !pixels) in.fail(where + "/camera", "a camera goes with pixels");
  CurveSpec spec;
  if (pixels) {
    // {"camera", "pixels"}: the camera sits beside the pixels, or at the top of a DESIGN.json.
    const bool own = j.contains("camera");
    if (!own && !design_camera) in.fail(where + "/pixels", "pixels need a \"camera\" beside them");
    const app::Camera camera = own ? app::parse_camera(in, j["camera"], where + "/camera")
                                   : app::parse_camera(in, *design_camera, "/camera");
    DesignPolyline p = design_from_rays(app::rays_from_pixels(in, camera, j["pixels"], where + "/pixels"));
    spec.vertices = std::move(p.vertices);
    spec.directions = std::move(p.directions);
  } else {
    // A curve may be empty while the designer places its first vertex; vertices need directions.
    const bool vertices = j.contains("vertices") && !(j["vertices"].is_array() && j["vertices"].empty());
    if (vertices && !j.contains("direction") && !j.contains("directions"))
      in.fail(where, "missing member \"directions\" (or \"direction\")");
    nlohmann::json item = nlohmann::json::object();
    item["vertices"] = j.contains("vertices") ? j["vertices"] : nlohmann::json::array();
    if (j.contains("direction")) item["direction"] = j["direction"];
    else item["directions"] = j.contains("directions") ? j["directions"] : nlohmann::json::array();
    app::DesignEntry entry = app::parse_polyline(in, item, where, nullptr, 0);
    spec.vertices = std::move(entry.polyline.vertices);
    spec.directions = std::move(entry.polyline.directions);
  }
  if (j.contains("id")) {
    spec.id = in.string(j["id"], where + "/id");
    if (!valid_curve_id(spec.id)) in.fail(where + "/id", "expected 1 to 64 of A-Z a-z 0-9 _ . -");
  }
  if (spec.directions.size() == 1) spec.directions.resize(spec.vertices.size(), spec.directions[0]);
  if (spec.vertices.size() > max_vertices)
    in.fail(where + "/vertices", std::to_string(spec.vertices.size()) + " vertices; at most " +
                                     std::to_string(max_vertices) + " per curve");
  if (j.contains("mode")) {
    try {
      spec.mode = parse_name<DrawMode>(in.string(j["mode"], where + "/mode"));
    } catch (const app::JsonError&) {
      throw;
    } catch (const Error& e) {
      in.fail(where + "/mode", e.what());
    }
  }
  if (j.contains("gamma")) spec.gamma = in.number(j["gamma"], where + "/gamma", app::Interval{0, 1});
  if (j.contains("degree")) spec.degree = static_cast<int>(in.integer(j["degree"], where + "/degree", 1, 15));
  if (j.contains("method")) spec.method = parse_method(in, j["method"], where + "/method");
  if (j.contains("closed")) spec.closed = in.boolean(j["closed"], where + "/closed");
  if (j.contains("hidden")) spec.hidden = in.boolean(j["hidden"], where + "/hidden");
  if (j.contains("name")) {
    spec.name = in.string(j["name"], where + "/name");
    if (!valid_curve_name(spec.name)) in.fail(where + "/name", "expected at most 64 characters, no control characters");
  }
  return spec;
}

bool valid_curve_name(const std::string& name) {
  std::size_t chars = 0;
  for (std::size_t i = 0; i < name.size(); ++chars) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f) return false;
    // U+0080..U+009F (C1 controls) are C2 80..C2 9F in UTF-8 (the parser has checked the encoding).
    if (c == 0xc2 && i + 1 < name.size() && static_cast<unsigned char>(name[i + 1]) <= 0x9f) return false;
    i += c < 0x80 ? 1 : c < 0xe0 ? 2 : c < 0xf0 ? 3 : 4;
  }
  return chars <= 64;
}

MirrorPlane parse_mirror_request(const app::JsonInput& in) {
  const nlohmann::json& j = in.root();
  if (!j.is_object()) in.fail("", "expected an object");
  in.allow_members(j, "", {"plane"});
  const nlohmann::json& plane = in.member(j, "", "plane");
  if (!plane.is_object()) in.fail("/plane", "expected an object {\"point\", \"normal\"}");
  in.allow_members(plane, "/plane", {"point", "normal"});
  MirrorPlane m;
  m.point = in.vec3(in.member(plane, "/plane", "point"), "/plane/point");
  m.normal = in.vec3(in.member(plane, "/plane", "normal"), "/plane/normal");
  if (!m.point.allFinite()) in.fail("/plane/point", "not finite");
  const double norm = m.normal.norm();
  if (!m.normal.allFinite() || !(norm > 0) || !std::isfinite(norm)) in.fail("/plane/normal", "zero or not finite");
  m.normal /= norm;
  return m;
}

std::vector<CurveSpec> parse_design_request(const app::JsonInput& in, std::size_t max_vertices) {
  const nlohmann::json& j = in.root();
  if (!j.is_object()) in.fail("", "expected an object");
  in.allow_members(j, "", {"polylines", "camera", "cloud"});  // "cloud": GET /api/design names it
  const auto& list = in.array(in.member(j, "", "polylines"), "/polylines");
  std::vector<CurveSpec> specs;
  const nlohmann::json* camera = j.contains("camera") ? &j["camera"] : nullptr;
  for (std::size_t i = 0; i < list.size(); ++i)
    specs.push_back(parse_curve_spec(in, list[i], "/polylines/" + std::to_string(i), max_vertices, camera));
  return specs;
}

ProjectRequest parse_project_request(const app::JsonInput& in, std::size_t max_rays) {
  const nlohmann::json& j = in.root();
  if (!j.is_object()) in.fail("", "expected an object");
  in.allow_members(j, "", {"rays", "camera", "pixels", "method"});
  ProjectRequest r;
  r.from_pixels = j.contains("pixels");
  if (r.from_pixels && j.contains("rays")) in.fail("/rays", "give rays, or a camera and pixels, not both");
  if (!r.from_pixels && j.contains("camera")) in.fail("/camera", "a camera goes with pixels");
  const std::size_t count = r.from_pixels ? in.array(j["pixels"], "/pixels").size()
                                          : in.array(in.member(j, "", "rays"), "/rays").size();
  if (count > max_rays)
    throw HttpError(413, std::to_string(count) + " rays; at most " + std::to_string(max_rays),
                    r.from_pixels ? "/pixels" : "/rays");
  if (r.from_pixels) {
    const app::Camera camera = app::parse_camera(in, in.member(j, "", "camera"), "/camera");
    r.rays = app::rays_from_pixels(in, camera, j["pixels"], "/pixels");
  } else {
    r.rays = app::parse_rays(in, j["rays"], "/rays");
  }
  if (j.contains("method")) r.method = parse_method(in, j["method"], "/method");
  return r;
}

FeatureParams parse_feature_params(const app::JsonInput& in, double spacing) {
  const nlohmann::json& j = in.root();
  if (!j.is_object()) in.fail("", "expected an object");
  in.allow_members(j, "", {"sigma", "sigma_factor", "neighbours", "slice_spacings", "axes", "smoothing_iterations",
                           "angle_deg", "min_length_spacings"});
  FeatureParams p;
  const double max_sigma = spacing > 0 ? kMaxSigmaSpacings / spacing : std::numeric_limits<double>::infinity();
  if (j.contains("sigma")) p.sigma = in.number(j["sigma"], "/sigma", app::Interval{0, max_sigma});
  if (j.contains("sigma_factor")) p.sigma_factor = in.number(j["sigma_factor"], "/sigma_factor", kSigmaFactor);
  if (j.contains("neighbours")) p.neighbours = static_cast<int>(in.integer(j["neighbours"], "/neighbours", 7, 200));
  if (j.contains("slice_spacings")) p.slice_spacings = in.number(j["slice_spacings"], "/slice_spacings", kSliceSpacings);
  if (j.contains("smoothing_iterations"))
    p.smoothing_iterations = static_cast<int>(in.integer(j["smoothing_iterations"], "/smoothing_iterations", -1, 100));
  if (j.contains("angle_deg")) p.angle_deg = in.number(j["angle_deg"], "/angle_deg", kAngleDeg);
  if (j.contains("min_length_spacings"))
    p.min_length_spacings = in.number(j["min_length_spacings"], "/min_length_spacings", kMinLengthSpacings);
  if (j.contains("axes") && j["axes"].is_string()) {
    if (j["axes"].get<std::string>() != "local") in.fail("/axes", "expected \"local\" or an array of \"x\", \"y\", \"z\"");
  } else if (j.contains("axes")) {
    p.local_axes = false;
    const auto& a = in.array(j["axes"], "/axes");
    p.axes[0] = p.axes[1] = p.axes[2] = false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string& name = in.string(a[i], "/axes/" + std::to_string(i));
      if (name != "x" && name != "y" && name != "z") in.fail("/axes/" + std::to_string(i), "expected \"x\", \"y\" or \"z\"");
      p.axes[name[0] - 'x'] = true;
    }
    if (!p.axes[0] && !p.axes[1] && !p.axes[2]) in.fail("/axes", "no axis");
  }
  return p;
}

nlohmann::json params_json(const FeatureParams& p) {
  nlohmann::json axes = nlohmann::json::array();
  for (int a = 0; a < 3; ++a)
    if (p.axes[a]) axes.push_back(std::string(1, static_cast<char>('x' + a)));
  return {{"sigma", p.sigma},
          {"sigma_factor", p.sigma_factor},
          {"neighbours", p.neighbours},
          {"slice_spacings", p.slice_spacings},
          {"axes", p.local_axes ? nlohmann::json("local") : axes},
          {"smoothing_iterations", p.smoothing_iterations},
          {"angle_deg", p.angle_deg},
          {"min_length_spacings", p.min_length_spacings}};
}

}  // namespace cloudcurves::server
