#pragma once
// How long and how much one client may take of the server's connections (connection_guard.h).
#include <cstddef>

namespace cloudcurves::server {

struct ConnectionLimits {
  int threads = 32;                             // request threads (at least 4)
  double header_timeout_s = 10;                 // request line and headers, from their first byte
  std::size_t max_header_bytes = 64u << 10;     // request line and headers together
  double body_timeout_s = 60;                   // the whole body, from the end of the headers
  double response_timeout_s = 120;              // the whole answer, from its first byte
  double stall_timeout_s = 10;                  // any single read or write
  double idle_timeout_s = 2;                    // keep-alive wait for the next request
  std::size_t max_requests = 100;               // per connection
  std::size_t max_connections_per_client = 16;  // per client address; the browser opens up to 6
};

}  // namespace cloudcurves::server
