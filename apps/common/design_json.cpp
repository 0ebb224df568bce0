#include "design_json.h"

#include <cloudcurves/sample/shoe_last_style.h>

#include <cmath>

namespace cloudcurves::app {
namespace {

nlohmann::json rounded(const Vec3d& p) {
  nlohmann::json j = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    const double v = std::round(p[k] * 1e4) / 1e4;
    j.push_back(v == 0 ? 0.0 : v);  // no "-0.0"
  }
  return j;
}

}  // namespace

std::vector<NamedDesign> style_lines_design(const sample::ShoeLast& last) {
  std::vector<NamedDesign> design;
  for (sample::StyleDesign& d : sample::shoe_last_style_design(last)) design.push_back({d.id, std::move(d.polyline)});
  return design;
}

nlohmann::json design_json(const std::vector<NamedDesign>& design) {
  nlohmann::json list = nlohmann::json::array();
  for (const NamedDesign& d : design) {
    nlohmann::json item;
    item["id"] = d.id;
    nlohmann::json vertices = nlohmann::json::array(), directions = nlohmann::json::array();
    for (const Vec3d& v : d.polyline.vertices) vertices.push_back(rounded(v));
    for (const Vec3d& n : d.polyline.directions) directions.push_back(rounded(n));
    item["vertices"] = std::move(vertices);
    if (d.polyline.directions.size() == 1) item["direction"] = directions[0];
    else item["directions"] = std::move(directions);
    list.push_back(std::move(item));
  }
  return nlohmann::json{{"polylines", std::move(list)}};
}

std::string design_text(const std::vector<NamedDesign>& design) {
  const nlohmann::json doc = design_json(design);
  std::string out = "{\"polylines\": [\n";
  const auto& list = doc["polylines"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& item = list[i];
    out += "  {\"id\": " + item["id"].dump() + ",\n";
    auto rows = [&](const char* key) {
      out += std::string("   \"") + key + "\": [\n";
      const auto& a = item[key];
      for (std::size_t k = 0; k < a.size(); ++k) out += "    " + a[k].dump() + (k + 1 < a.size() ? ",\n" : "\n");
      out += "   ]";
    };
    rows("vertices");
    out += ",\n";
    if (item.contains("direction")) out += "   \"direction\": " + item["direction"].dump();
    else rows("directions");
    out += i + 1 < list.size() ? "},\n" : "}\n";
  }
  out += "]}\n";
  return out;
}

}  // namespace cloudcurves::app
