#pragma once
// The line `serve --log` prints per request. The path is the client's: decoded, it may hold
// escape sequences that drive the terminal (%1b) or line breaks that fake further lines (%0a).
#include <string>
#include <string_view>

namespace cloudcurves::server {

// "METHOD PATH -> STATUS", with every byte of METHOD and PATH outside printable ASCII, and %
// itself, written back as %XX: the line shows what the client sent and holds nothing else.
std::string log_line(std::string_view method, std::string_view path, int status);

}  // namespace cloudcurves::server
