#pragma once
// Internal: small helpers shared by the SVG writers (curves.cpp's preview, the illustration).
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace cloudcurves::export_detail {

// Text and attribute values with & < > " ' escaped.
inline std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// `v` with at most `decimals` digits after the point (fixed, so files compare as text), trailing
// zeros dropped, never "-0"; "0" for a value that is not finite.
inline std::string fixed(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

}  // namespace cloudcurves::export_detail
