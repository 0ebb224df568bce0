#pragma once
// The property fuzz/server_request_fuzz.cpp checks, shared with tests/server_request_fuzz_test.cpp,
// which replays its seeds and crashers. An input is an endpoint (its first byte) and a JSON body
// (the rest), read by the server's request parser (apps/server/request_params.h) as the server
// reads it, unknown members refused. It must give parameters inside their documented ranges, or
// be refused with app::JsonError at a JSON pointer that exists in the document ("" for the whole
// of it), or with HttpError 413 for a count over the limit. Nothing else: no other exception, no
// refusal that points nowhere, no NaN or zero direction let through.
#include <cloudcurves/core/error.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "http_error.h"
#include "json_input.h"
#include "request_params.h"

namespace cloudcurves::fuzz {

inline constexpr std::size_t kMaxVertices = 32;  // small, so that the limits are reached
inline constexpr std::size_t kMaxRays = 32;
inline constexpr double kSpacing = 0.5;  // sigma is then at most 10 / 0.5

inline bool resolves(const nlohmann::json& root, const std::string& pointer) {
  if (pointer.empty()) return true;
  try {
    return root.contains(nlohmann::json::json_pointer(pointer));
  } catch (const nlohmann::json::exception&) {
    return false;  // not even a valid pointer
  }
}

inline bool usable(const Vec3d& direction) { return direction.allFinite() && direction.norm() > 0; }

inline std::string check_rays(const std::vector<Ray>& rays) {
  if (rays.size() > kMaxRays) return "more rays than the limit";
  for (const Ray& r : rays)
    if (!r.origin.allFinite() || !usable(r.direction)) return "a ray that is not finite or has no direction";
  return {};
}

inline std::string check_curve(const server::CurveSpec& c) {
  if (!c.id.empty() && !server::valid_curve_id(c.id)) return "an invalid curve id: " + c.id;
  if (c.vertices.size() > kMaxVertices) return "more vertices than the limit";
  if (c.directions.size() != c.vertices.size()) return "directions and vertices differ in number";
  for (std::size_t i = 0; i < c.vertices.size(); ++i)
    if (!c.vertices[i].allFinite() || !usable(c.directions[i])) return "a vertex that is not finite or has no direction";
  if (!(c.gamma >= 0 && c.gamma <= 1)) return "gamma outside [0, 1]";
  if (c.degree < 1 || c.degree > 15) return "degree outside [1, 15]";
  return {};
}

inline std::string check_features(const server::FeatureParams& p) {
  if (!(p.sigma >= 0 && p.sigma <= 10 / kSpacing)) return "sigma out of range";
  if (!(p.sigma_factor >= 0.01 && p.sigma_factor <= 100)) return "sigma_factor out of range";
  if (p.neighbours < 7 || p.neighbours > 200) return "neighbours out of range";
  if (!(p.slice_spacings >= 0.5 && p.slice_spacings <= 100)) return "slice_spacings out of range";
  if (p.smoothing_iterations < -1 || p.smoothing_iterations > 100) return "smoothing_iterations out of range";
  if (!(p.angle_deg >= 0 && p.angle_deg < 180)) return "angle_deg out of range";
  if (!(p.min_length_spacings >= 0 && p.min_length_spacings <= 1000)) return "min_length_spacings out of range";
  if (!p.local_axes && !p.axes[0] && !p.axes[1] && !p.axes[2]) return "no axis";
  // What params_json writes reads back to the same parameters.
  app::JsonInput again(server::params_json(p), "again");
  again.refuse_unknown_members();
  const server::FeatureParams q = server::parse_feature_params(again, kSpacing);
  if (q.sigma != p.sigma || q.sigma_factor != p.sigma_factor || q.neighbours != p.neighbours ||
      q.slice_spacings != p.slice_spacings || q.local_axes != p.local_axes || q.axes[0] != p.axes[0] ||
      q.axes[1] != p.axes[1] || q.axes[2] != p.axes[2] || q.smoothing_iterations != p.smoothing_iterations ||
      q.angle_deg != p.angle_deg || q.min_length_spacings != p.min_length_spacings)
    return "params_json does not read back to the same parameters";
  return {};
}

// Empty when the property holds, else what broke it.
inline std::string check_server_request(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return {};
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  nlohmann::json root;
  try {
    root = app::JsonInput::from_text(text, "fuzz").root();
  } catch (const app::JsonError& e) {
    return e.pointer().empty() ? std::string() : "a syntax error with a pointer: " + std::string(e.what());
  } catch (const std::exception& e) {
    return std::string("reading the JSON threw something other than JsonError: ") + e.what();
  }
  app::JsonInput in(root, "fuzz");
  in.refuse_unknown_members();
  try {
    switch (data[0] % 4) {
      case 0: return check_features(server::parse_feature_params(in, kSpacing));
      case 1: return check_curve(server::parse_curve_spec(in, root, "", kMaxVertices));
      case 2: {
        const std::vector<server::CurveSpec> design = server::parse_design_request(in, kMaxVertices);
        for (const auto& c : design) {
          const std::string fault = check_curve(c);
          if (!fault.empty()) return fault;
        }
        return {};
      }
      default: return check_rays(server::parse_project_request(in, kMaxRays).rays);
    }
  } catch (const app::JsonError& e) {
    if (!resolves(root, e.pointer())) return "refused at a pointer not in the document: " + std::string(e.what());
  } catch (const server::HttpError& e) {
    if (e.status() != 413 || !resolves(root, e.pointer()))
      return "HttpError " + std::to_string(e.status()) + " at \"" + e.pointer() + "\": " + e.what();
  } catch (const std::exception& e) {
    return std::string("a refusal without a JSON pointer: ") + e.what();
  }
  return {};
}

}  // namespace cloudcurves::fuzz
