#include "request_body.h"

#include <cstdint>

#include "connection_guard.h"
#include "http_error.h"

namespace cloudcurves::server {

namespace {

[[noreturn]] void too_large(httplib::Response& res, std::size_t max_bytes) {
  GuardedHttpServer::close_after_response(res);
  throw HttpError(413, "request body too large (at most " + std::to_string(max_bytes) + " bytes)");
}

}  // namespace

void check_length(const httplib::Request& req, httplib::Response& res, std::size_t max_bytes) {
  // request_form.cpp has checked that a Content-Length is a number.
  if (req.has_header("Content-Length") && req.get_header_value<std::uint64_t>("Content-Length") > max_bytes)
    too_large(res, max_bytes);
}

std::string read_body(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader,
                      std::size_t max_bytes) {
  check_length(req, res, max_bytes);
  std::string body;
  bool over = false;
  const bool read = reader([&](const char* data, std::size_t size) {
    if (size > max_bytes - body.size()) {
      over = true;
      return false;  // stops reading here
    }
    body.append(data, size);
    return true;
  });
  if (over) too_large(res, max_bytes);
  if (!read) {
    GuardedHttpServer::close_after_response(res);
    throw HttpError(400, "the request body could not be read (cut short, malformed chunks, or too slow)");
  }
  return body;
}

}  // namespace cloudcurves::server
