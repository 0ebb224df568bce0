#pragma once
// Who may use the server, checked before a request is routed and before its body is read.
//  - Host: only this server's own names with its port. A DNS-rebinding page (a site whose name
//    now resolves to 127.0.0.1) sends its own name, say 127.0.0.1.evil.example, and is refused.
//  - A secret token, made per run and printed in the page's URL, on every /api/ call: the query
//    parameter `token` or `Authorization: Bearer TOKEN`. Another user of this computer, or a page
//    that guessed the port, has not seen it. The page's own files (the bundle compiled into the
//    program, the same for every run and cloud) need none: they hold no data, and the page
//    cannot start without the token in its URL.
//  - Origin: POST/PUT/DELETE from another origin are refused.
#include <string>

namespace httplib {
struct Request;  // the CLI includes this header without cpp-httplib's
}

namespace cloudcurves::server {

struct AccessPolicy {
  std::string bind_host;  // the address listened on (ServerOptions::host)
  int port = 0;           // the port listened on
  std::string token;      // what /api/ calls must carry; empty: nothing
};

// Throws HttpError: 403 for a foreign Host or Origin or a wrong token, 401 for a missing token.
void check_access(const httplib::Request& req, const AccessPolicy& policy);

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(const std::string& host);

// 24 bytes from the kernel's random source (getrandom), as 48 hex digits. Throws Error if the
// kernel gives none.
std::string random_token();

// 1 to 256 of A-Z a-z 0-9 . _ ~ - (a token goes into a URL as it is).
bool valid_token(const std::string& token);

}  // namespace cloudcurves::server
