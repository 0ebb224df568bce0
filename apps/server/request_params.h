#pragma once
// The server's request bodies read into parameters: curves, designs, projections and the feature
// panel. No HTTP here, so that fuzz/server_request_fuzz.cpp drives these alone. The server's
// JsonInput refuses unknown members (JsonInput::refuse_unknown_members), so a misspelt key is a
// 400 naming it instead of a silent default; range errors quote the value sent and the range.
// Faults throw app::JsonError at the JSON pointer of the faulty value; a count over a limit
// throws HttpError 413.
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/project/projection.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "feature_params.h"
#include "json_input.h"

namespace cloudcurves::server {

struct CurveSpec {
  std::string id;                   // valid_curve_id; empty on create: the store names it
  std::vector<Vec3d> vertices;      // world coordinates; 0 or 1 vertices is an incomplete curve
  std::vector<Vec3d> directions;    // one per vertex
  DrawMode mode = DrawOptions{}.mode;  // the library's defaults, as the CLI's draw
  double gamma = DrawOptions{}.gamma;
  int degree = DrawOptions{}.degree;
  ProjectionMethod method = ProjectionOptions{}.method;
  bool closed = false;              // DrawOptions::closed: the curve returns to its first vertex
  std::string name;                 // valid_curve_name; empty: the id stands for it
  bool hidden = false;              // the page neither draws nor picks it; exports keep it
};

// At most 64 characters (code points), none a control character.
bool valid_curve_name(const std::string& name);

// A mirror plane (POST /api/curves/{id}/mirror): {"plane": {"point": [x, y, z], "normal": [x, y,
// z]}}, world coordinates; the normal need not be unit but must be finite and not zero.
struct MirrorPlane {
  Vec3d point, normal;  // normal unit
};
MirrorPlane parse_mirror_request(const app::JsonInput& in);

// 1 to 64 of A-Z a-z 0-9 _ . - (so an id is safe in a URL path and a file name).
bool valid_curve_id(const std::string& id);

// A curve at `where`: {"id"?, "vertices"?, "directions" | "direction"?, "mode"?, "gamma"?,
// "degree"?, "method"?, "closed"?, "name"?, "hidden"?}, or {"camera", "pixels"} in place of vertices and directions. No vertices
// is an empty curve; more than `max_vertices` is refused. `design_camera` (a design's top-level
// "camera", at /camera) serves pixels without a camera beside them.
CurveSpec parse_curve_spec(const app::JsonInput& in, const nlohmann::json& j, const std::string& where,
                           std::size_t max_vertices, const nlohmann::json* design_camera = nullptr);

// PUT /api/design: {"polylines": [curve, ...], "camera"?, "cloud"?}: GET /api/design's answer, or
// a DESIGN.json of the CLI, whose top-level camera serves the pixel polylines without their own.
std::vector<CurveSpec> parse_design_request(const app::JsonInput& in, std::size_t max_vertices);

struct ProjectRequest {
  std::vector<Ray> rays;      // world coordinates
  bool from_pixels = false;   // made from a camera and pixels (the answer then includes the rays)
  ProjectionMethod method = ProjectionMethod::robust;
};
// POST /api/project: {"rays": [{"p", "n"}, ...]} or {"camera", "pixels": [[x, y], ...]}, with
// "method"? ("robust" or "paper"). More than `max_rays` rays or pixels: HttpError 413.
ProjectRequest parse_project_request(const app::JsonInput& in, std::size_t max_rays);

// POST /api/features; every member is optional (FeatureParams' defaults). `spacing` is the cloud's
// point spacing, which bounds sigma (see kMaxSigmaSpacings in the source).
FeatureParams parse_feature_params(const app::JsonInput& in, double spacing);
// The parameters as parse_feature_params reads them (GET /api/features' defaults, a job's params).
nlohmann::json params_json(const FeatureParams& params);

}  // namespace cloudcurves::server
