#include "feature_drawing.h"

#include <algorithm>
#include <cmath>

#include "http_error.h"

namespace cloudcurves::server {

namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return parts;
    start = comma + 1;
  }
}

}  // namespace

IllustrationOptions illustration_query(const httplib::Request& req) {
  IllustrationOptions o;
  if (req.has_param("views")) {
    const std::string text = req.get_param_value("views");
    o.views.clear();
    for (const std::string& v : split(text)) {
      if (v != "front" && v != "back" && v != "left" && v != "right")
        throw HttpError(400, "views=\"" + text + "\": \"" + v + "\" is not a view (front, back, left, right)");
      if (std::find(o.views.begin(), o.views.end(), v) != o.views.end())
        throw HttpError(400, "views=\"" + text + "\": \"" + v + "\" is given twice");
      o.views.push_back(v);
    }
  }
  if (req.has_param("style")) {
    const std::string style = req.get_param_value("style");
    if (style != "lithic" && style != "analysis")
      throw HttpError(400, "style=\"" + style + "\": expected lithic or analysis");
    o.style = style == "lithic" ? IllustrationStyle::lithic : IllustrationStyle::analysis;
  }
  if (req.has_param("unit")) {
    o.unit = req.get_param_value("unit");
    if (o.unit.empty() || o.unit.size() > 16 ||
        !std::all_of(o.unit.begin(), o.unit.end(), [](unsigned char c) { return std::isalnum(c) || c == '_'; }))
      throw HttpError(400, "unit=\"" + o.unit + "\": expected 1 to 16 letters or digits (mm, m, in...)");
  }
  o.scale = 0;
  if (req.has_param("scale")) {
    const std::string text = req.get_param_value("scale");
    double scale = -1;
    try {
      std::size_t used = 0;
      scale = std::stod(text, &used);
      if (used != text.size()) scale = -1;
    } catch (const std::exception&) {
      scale = -1;
    }
    if (!(scale >= 0 && std::isfinite(scale)))
      throw HttpError(400, "scale=\"" + text + "\": expected a number >= 0 (print mm per cloud unit; 0: automatic)");
    o.scale = scale;
  }
  return o;
}

std::vector<FeatureLine> listed_lines(const FeatureLines& lines) {
  std::vector<FeatureLine> out;
  for (const FeatureLine& l : lines.lines)
    if (l.polyline.size() >= 2) out.push_back(l);
  return out;
}

std::string IllustrationCache::draw(const std::string& key, const Cloud& cloud, double spacing,
                                    const std::vector<FeatureLine>& lines, IllustrationOptions options) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (key == key_) return svg_;
  }
  const double length = bounding_box(cloud).extent().maxCoeff();
  if (!(options.scale > 0)) options.scale = automatic_scale(length, options.unit);
  options.spacing = spacing;
  std::string svg = draw_illustration(cloud, lines, options).svg;  // outside the lock: it takes a while
  std::lock_guard<std::mutex> lock(mutex_);
  key_ = key;
  svg_ = svg;
  return svg;
}

}  // namespace cloudcurves::server
