#include "requests.h"

#include <cloudcurves/core/error.h>

namespace cloudcurves::app {

nlohmann::json vec3_json(const Vec3d& p) { return {p.x(), p.y(), p.z()}; }

Camera parse_camera(const JsonInput& in, const nlohmann::json& j, const std::string& where) {
  in.allow_members(j, where, {"view", "projection", "viewport"});
  Camera c;
  c.view = in.numbers<16>(in.member(j, where, "view"), where + "/view");
  c.projection = in.numbers<16>(in.member(j, where, "projection"), where + "/projection");
  const auto vp = in.numbers<4>(in.member(j, where, "viewport"), where + "/viewport");
  c.viewport = {vp[0], vp[1], vp[2], vp[3]};
  return c;
}

std::vector<Ray> rays_from_pixels(const JsonInput& in, const Camera& camera, const nlohmann::json& pixels,
                                  const std::string& where) {
  in.array(pixels, where);
  std::vector<Ray> rays;
  rays.reserve(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const std::string at = where + "/" + std::to_string(i);
    const auto px = in.numbers<2>(pixels[i], at);
    try {
      rays.push_back(camera_ray(camera.view, camera.projection, camera.viewport, px[0], px[1]).ray);
    } catch (const Error& e) {
      in.fail(at, e.what());
    }
  }
  return rays;
}

std::vector<Ray> parse_rays(const JsonInput& in, const nlohmann::json& list, const std::string& where) {
  in.array(list, where);
  std::vector<Ray> rays;
  rays.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + "/" + std::to_string(i);
    in.allow_members(list[i], at, {"p", "n"});
    Ray r;
    r.origin = in.vec3(in.member(list[i], at, "p"), at + "/p");
    r.direction = in.vec3(in.member(list[i], at, "n"), at + "/n");
    if (r.direction.norm() == 0) in.fail(at + "/n", "zero direction");
    rays.push_back(r);
  }
  return rays;
}

DesignEntry parse_polyline(const JsonInput& in, const nlohmann::json& item, const std::string& where,
                           const nlohmann::json* camera, std::size_t min_vertices) {
  if (!item.is_object()) in.fail(where, "expected an object");
  DesignEntry entry;
  if (item.contains("id")) {
    const auto& id = item["id"];
    if (!id.is_string() && !id.is_number_integer()) in.fail(where + "/id", "expected a string or integer");
    entry.id = id.is_string() ? id.get<std::string>() : std::to_string(id.get<long long>());
  }
  if (item.contains("closed")) entry.closed = in.boolean(item["closed"], where + "/closed");
  const std::string need = "at least " + std::to_string(min_vertices) + (min_vertices == 1 ? " is" : " are") + " needed";
  DesignPolyline& poly = entry.polyline;
  if (item.contains("pixels")) {
    if (camera == nullptr) in.fail(where + "/pixels", "pixels need a top-level \"camera\"");
    const auto& pixels = in.array(item["pixels"], where + "/pixels");
    if (pixels.size() < min_vertices) in.fail(where + "/pixels", std::to_string(pixels.size()) + " pixel(s); " + need);
    poly = design_from_rays(rays_from_pixels(in, parse_camera(in, *camera, "/camera"), pixels, where + "/pixels"));
    return entry;
  }
  const auto& vertices = in.array(in.member(item, where, "vertices"), where + "/vertices");
  if (vertices.size() < min_vertices) in.fail(where + "/vertices", std::to_string(vertices.size()) + " vertices; " + need);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    poly.vertices.push_back(in.vec3(vertices[i], where + "/vertices/" + std::to_string(i)));
  const bool many = item.contains("directions");
  if (many) {
    const auto& dirs = in.array(item["directions"], where + "/directions");
    if (dirs.size() != vertices.size())
      in.fail(where + "/directions",
              std::to_string(dirs.size()) + " directions for " + std::to_string(vertices.size()) + " vertices");
    for (std::size_t i = 0; i < dirs.size(); ++i)
      poly.directions.push_back(in.vec3(dirs[i], where + "/directions/" + std::to_string(i)));
  } else {
    poly.directions.push_back(in.vec3(in.member(item, where, "direction"), where + "/direction"));
  }
  for (std::size_t i = 0; i < poly.directions.size(); ++i)
    if (poly.directions[i].norm() == 0)
      in.fail(where + (many ? "/directions/" + std::to_string(i) : "/direction"), "zero direction");
  return entry;
}

std::vector<DesignEntry> parse_design(const JsonInput& in, std::size_t min_vertices) {
  const auto& list = in.array(in.member(in.root(), "", "polylines"), "/polylines");
  if (list.empty()) in.fail("/polylines", "no polylines");
  const nlohmann::json* camera = in.root().contains("camera") ? &in.root()["camera"] : nullptr;
  std::vector<DesignEntry> design;
  for (std::size_t c = 0; c < list.size(); ++c)
    design.push_back(parse_polyline(in, list[c], "/polylines/" + std::to_string(c), camera, min_vertices));
  return design;
}

nlohmann::json projection_json(const ProjectionResult& r, const Vec3d& origin) {
  nlohmann::json j;
  if (r.status == ProjectionStatus::miss || !r.point.allFinite()) j["p"] = nullptr;
  else j["p"] = vec3_json(r.point + origin);
  j["iterations"] = r.iterations;
  j["subcloud"] = r.subcloud_size;
  j["status"] = to_string(r.status);
  return j;
}

}  // namespace cloudcurves::app
