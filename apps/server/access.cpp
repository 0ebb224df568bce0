#include "access.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <sys/random.h>

#include <algorithm>
#include <cctype>
#include <cerrno>

#include "http_error.h"

namespace cloudcurves::server {

namespace {

bool iequals(const std::string& a, const std::string& b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](unsigned char x, unsigned char y) { return std::tolower(x) == std::tolower(y); });
}

bool is_ipv4_literal(const std::string& s) {
  in_addr a;
  return inet_pton(AF_INET, s.c_str(), &a) == 1;  // exactly a.b.c.d: no "127.1", no trailing name
}

bool is_bracketed_ipv6_literal(const std::string& s) {
  if (s.size() < 3 || s.front() != '[' || s.back() != ']') return false;
  in6_addr a;
  return inet_pton(AF_INET6, s.substr(1, s.size() - 2).c_str(), &a) == 1;
}

// The bind address as a Host header writes it ("::1" -> "[::1]").
std::string host_form(const std::string& address) {
  return address.find(':') != std::string::npos && address.front() != '[' ? "[" + address + "]" : address;
}

// Whether a Host header names this server: NAME or NAME:PORT with NAME one of its names and PORT
// its port (no port means 80).
bool is_own_host(const std::string& header, const AccessPolicy& policy) {
  std::string name = header, port = "80";
  const std::size_t colon = header.rfind(':');
  if (colon != std::string::npos && header.find(']', colon) == std::string::npos) {
    name = header.substr(0, colon);
    port = header.substr(colon + 1);
  }
  if (port != std::to_string(policy.port)) return false;
  if (name == "127.0.0.1" || iequals(name, "localhost") || name == "[::1]") return true;
  if (iequals(name, host_form(policy.bind_host))) return true;
  // Listening beyond this computer, the server is reached by its addresses. A DNS name other than
  // localhost is refused: that is what a rebinding page sends.
  return !is_loopback_address(policy.bind_host) && (is_ipv4_literal(name) || is_bracketed_ipv6_literal(name));
}

// Compares in a time that does not depend on where the strings differ.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The token a request carries, if any.
bool carried_token(const httplib::Request& req, std::string& token) {
  const std::string auth = req.get_header_value("Authorization");
  if (auth.size() > 7 && iequals(auth.substr(0, 7), "Bearer ")) {
    token = auth.substr(7);
    return true;
  }
  if (req.has_param("token")) {
    token = req.get_param_value("token");
    return true;
  }
  return false;
}

}  // namespace

bool is_loopback_address(const std::string& host) {
  if (iequals(host, "localhost") || host == "::1" || host == "[::1]") return true;
  in_addr a;
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

void check_access(const httplib::Request& req, const AccessPolicy& policy) {
  const std::string host = req.get_header_value("Host");
  if (!is_own_host(host, policy))
    throw HttpError(403, "Host \"" + host + "\" is not this server (it answers " + host_form(policy.bind_host) + ":" +
                             std::to_string(policy.port) + ", 127.0.0.1, localhost and [::1] on its port only)");
  if (req.method == "POST" || req.method == "PUT" || req.method == "DELETE") {
    if (req.has_header("Origin") && req.get_header_value("Origin") != "http://" + host)
      throw HttpError(403, "cross-origin request from \"" + req.get_header_value("Origin") + "\" refused");
  }
  if (policy.token.empty() || req.path.rfind("/api/", 0) != 0) return;
  std::string token;
  if (!carried_token(req, token))
    throw HttpError(401, "this API needs the token of the address cloudcurves serve printed (?token=... or "
                         "Authorization: Bearer ...)");
  if (!same_secret(token, policy.token)) throw HttpError(403, "wrong token");
}

std::string random_token() {
  unsigned char bytes[24];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error("serve: the kernel gave no random bytes for the token");
    got += static_cast<std::size_t>(n);
  }
  static const char hex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += hex[b >> 4];
    token += hex[b & 15];
  }
  return token;
}

bool valid_token(const std::string& token) {
  return !token.empty() && token.size() <= 256 && std::all_of(token.begin(), token.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '_' || c == '~' || c == '-';
  });
}

}  // namespace cloudcurves::server
