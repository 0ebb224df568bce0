#include "request_form.h"

#include <algorithm>
#include <cctype>

#include "http_error.h"

namespace cloudcurves::server {

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The media type of a Content-Type, lower case, without parameters.
std::string media_type(const std::string& value) {
  std::string type = value.substr(0, value.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  return lower(type);
}

}  // namespace

bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t more;  // continuation bytes
    unsigned min, code;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if ((c & 0xe0) == 0xc0) more = 1, min = 0x80, code = c & 0x1f;
    else if ((c & 0xf0) == 0xe0) more = 2, min = 0x800, code = c & 0x0f;
    else if ((c & 0xf8) == 0xf0) more = 3, min = 0x10000, code = c & 0x07;
    else return false;
    if (s.size() - i <= more) return false;
    for (std::size_t k = 1; k <= more; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xc0) != 0x80) return false;
      code = (code << 6) | (d & 0x3f);
    }
    if (code < min || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return false;
    i += more + 1;
  }
  return true;
}

bool has_body(const httplib::Request& req) {
  return req.has_header("Transfer-Encoding") ||
         (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0");
}

void check_form(const httplib::Request& req, std::string_view body_type) {
  const std::string& m = req.method;
  if (m != "GET" && m != "HEAD" && m != "POST" && m != "PUT" && m != "DELETE")
    throw HttpError(405, "method " + m + " is not part of this API (GET, HEAD, POST, PUT, DELETE)");
  if (!valid_utf8(req.path)) throw HttpError(400, "the path is not UTF-8");
  for (const auto& [key, value] : req.params)
    if (!valid_utf8(key) || !valid_utf8(value)) throw HttpError(400, "the query is not UTF-8");
  if (req.get_header_value_count("Content-Length") > 1 || req.get_header_value_count("Transfer-Encoding") > 1)
    throw HttpError(400, "a framing header given twice");
  if (req.has_header("Content-Length") && !all_digits(req.get_header_value("Content-Length")))
    throw HttpError(400, "Content-Length is not a number");
  if (req.has_header("Transfer-Encoding") && lower(req.get_header_value("Transfer-Encoding")) != "chunked")
    throw HttpError(501, "Transfer-Encoding other than chunked is not supported");
  if (req.has_header("Content-Length") && req.has_header("Transfer-Encoding"))
    throw HttpError(400, "both Content-Length and Transfer-Encoding");
  if (m != "POST" && m != "PUT") {
    if (has_body(req)) throw HttpError(400, m + " takes no body here");
    return;
  }
  if (!req.has_header("Content-Length") && !req.has_header("Transfer-Encoding"))
    throw HttpError(411, "a body needs a Content-Length or chunks");
  if (media_type(req.get_header_value("Content-Type")) != body_type)
    throw HttpError(415, "expected Content-Type: " + std::string(body_type));
  const std::string coding = lower(req.get_header_value("Content-Encoding"));
  if (!coding.empty() && coding != "identity") throw HttpError(415, "compressed bodies are not accepted");
}

}  // namespace cloudcurves::server
