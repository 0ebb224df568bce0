#pragma once
// The form of a request, checked before it is routed and before its body is read: a method the
// API has, a body only on POST and PUT, and there JSON with a length or in chunks, uncompressed;
// a path and query in UTF-8. Anything else is refused rather than half served: cpp-httplib would
// read a body nobody asked for whole, or leave it to be parsed as the next request.
#include <httplib.h>

#include <string>
#include <string_view>

namespace cloudcurves::server {

// Throws HttpError: 405 another method, 400 a body where none is read, a malformed length or a
// path or query that is not UTF-8, 411 POST/PUT without a length, 415 not JSON or compressed,
// 501 a transfer coding other than chunked. `body_type`: the media type a body must have (the
// cloud upload's is application/octet-stream).
void check_form(const httplib::Request& req, std::string_view body_type = "application/json");

// Whether the request announces a body (Content-Length above 0, or a Transfer-Encoding).
bool has_body(const httplib::Request& req);

// Strict UTF-8: no overlong forms, no surrogates, nothing above U+10FFFF.
bool valid_utf8(std::string_view text);

}  // namespace cloudcurves::server
