#include "request_log.h"

namespace cloudcurves::server {

namespace {

void append_escaped(std::string& out, std::string_view text) {
  static const char hex[] = "0123456789ABCDEF";
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c > 0x20 && c < 0x7f && c != '%') {
      out += ch;
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
}

}  // namespace

std::string log_line(std::string_view method, std::string_view path, int status) {
  std::string line;
  append_escaped(line, method);
  line += ' ';
  append_escaped(line, path);
  line += " -> " + std::to_string(status);
  return line;
}

}  // namespace cloudcurves::server
