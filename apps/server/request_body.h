#pragma once
// Reading a request body with a size limit that holds for every framing. cpp-httplib's
// set_payload_max_length checks a Content-Length only (and then reads the whole body before it
// answers); a chunked body it reads whole, whatever its size. Here the limit is checked on the
// bytes as they arrive, chunked, sized or decompressed alike, and passing it answers 413 at once.
#include <httplib.h>

#include <cstddef>
#include <string>

namespace cloudcurves::server {

// Throws HttpError 413 when the request announces a body over `max_bytes` (its Content-Length),
// and has the connection closed after the answer: for a client that waits (Expect: 100-continue)
// before it sends the body.
void check_length(const httplib::Request& req, httplib::Response& res, std::size_t max_bytes);

// The body of `req`, read through `reader`. Throws HttpError 413 as soon as it passes `max_bytes`
// (a Content-Length above it before reading anything), 400 when it cannot be read (cut short, bad
// chunks, a stalled client); either way the connection closes after the answer, since the rest
// of the body is never read.
std::string read_body(const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader,
                      std::size_t max_bytes);

}  // namespace cloudcurves::server
