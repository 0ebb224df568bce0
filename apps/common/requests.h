#pragma once
// The JSON request and response shapes shared by `cloudcurves project` / `draw` and the server's
// /api/project and /api/curves: rays, cameras with pixels (method.md A.4), design polylines, and
// projection results. Coordinates in these documents are world coordinates. Rays and cameras
// refuse members other than theirs when the JsonInput refuses unknown members (the server's does;
// the CLI's request files are read as before).
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/project/camera.h>
#include <cloudcurves/project/projection.h>

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "json_input.h"

namespace cloudcurves::app {

nlohmann::json vec3_json(const Vec3d& p);

// {"view": [16], "projection": [16], "viewport": [x, y, width, height]}: OpenGL / three.js
// column-major matrices, viewport from the top-left in pixels (camera.h).
struct Camera {
  std::array<double, 16> view{}, projection{};
  Viewport viewport;
};
Camera parse_camera(const JsonInput& in, const nlohmann::json& j, const std::string& where);

// Camera rays (method.md A.4) through the pixels [[px, py], ...] at `where`; a pixel that cannot be
// unprojected is a JsonError at its index.
std::vector<Ray> rays_from_pixels(const JsonInput& in, const Camera& camera, const nlohmann::json& pixels,
                                  const std::string& where);

// [{"p": [x, y, z], "n": [x, y, z]}, ...] at `where`; a zero direction is refused.
std::vector<Ray> parse_rays(const JsonInput& in, const nlohmann::json& list, const std::string& where);

// One design polyline of a DESIGN.json: {"id"?: string | integer, "vertices": [[x, y, z], ...],
// "directions": [[x, y, z], ...] | "direction": [x, y, z]} or {"id"?, "pixels": [[px, py], ...]}
// when `camera` (the document's top-level "camera") is given, and "closed"?: bool (default false:
// the curve returns to its first vertex). World coordinates.
struct DesignEntry {
  std::string id;
  DesignPolyline polyline;
  bool closed = false;
};
DesignEntry parse_polyline(const JsonInput& in, const nlohmann::json& item, const std::string& where,
                           const nlohmann::json* camera, std::size_t min_vertices = 2);

// The whole {"camera"?: ..., "polylines": [...]} document; at least one polyline of at least
// `min_vertices` vertices each.
std::vector<DesignEntry> parse_design(const JsonInput& in, std::size_t min_vertices = 2);

// {"p": [x, y, z] (world) or null for a miss, "iterations", "subcloud", "status"}.
nlohmann::json projection_json(const ProjectionResult& result, const Vec3d& origin);

}  // namespace cloudcurves::app
