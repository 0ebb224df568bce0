#pragma once
// The HTTP server's connections, bounded. cpp-httplib gives each connection a pool thread for as
// long as it lives and times out single reads only, so a client that sends a header line a second,
// a body a byte at a time, or that leaves connections open holds threads as long as it likes (33
// such clients blocked every request of a 32-thread server). GuardedHttpServer runs the connection
// loop itself (process_and_close_socket, the hook cpp-httplib's own TLS server overrides) and
// bounds each phase of a request (the numbers are ConnectionLimits'):
//  - the request line and headers must arrive within header_timeout_s and max_header_bytes, a
//    body within body_timeout_s, and the answer be taken within response_timeout_s;
//  - nothing moving for stall_timeout_s ends any phase;
//  - a keep-alive connection waits idle_timeout_s for its next request, and serves max_requests;
//  - one client address holds at most max_connections_per_client connections;
//  - when a connection arrives and every thread is taken, the connection that has waited longest
//    for a request (idle, or still sending its headers) is closed to make room, so slow or idle
//    clients never keep a new request waiting; only requests being answered hold their thread.
#include <httplib.h>

#include <memory>

#include "connection_limits.h"

namespace cloudcurves::server {

class GuardedHttpServer : public httplib::Server {
 public:
  explicit GuardedHttpServer(const ConnectionLimits& limits);
  ~GuardedHttpServer() override;

  // Stops accepting connections, from any thread, also before listen_after_bind() has begun
  // (which then returns at once): cpp-httplib's stop() does nothing until the server runs, so a
  // Ctrl-C while the cloud was loading was lost. In-flight requests finish.
  void close_listener();

  // From a handler, on its connection's thread: the connection closes after this answer, which
  // says so (Connection: close). For a request whose body is left unread.
  static void close_after_response(httplib::Response& res);

 private:
  struct Registry;  // the open connections
  bool process_and_close_socket(socket_t sock) override;

  ConnectionLimits limits_;
  std::unique_ptr<Registry> registry_;
};

}  // namespace cloudcurves::server
