#pragma once
// The server under test, in process on a free port, with a client that carries its token, and a
// raw-socket client for requests no HTTP library sends (hostile paths, framings, slow clients).
// Waits are bounded by generous "does not hang" limits, never asserted as timings.
//
// Eigen comes before httplib.h, whose <resolv.h> defines a macro `_res` that breaks Eigen.
#include <cloudcurves/core/cloud.h>

#include "server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace cloudcurves::test {

// The plane z = 0 sampled on a unit grid over [0, 100]^2, world-shifted by `origin`.
inline Cloud plane_cloud(const Vec3d& origin = Vec3d::Zero()) {
  Cloud c;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) c.points.emplace_back(float(i), float(j), 0.f);
  c.origin = origin;
  return c;
}

inline const std::string kJsonType = "application/json";

// A client on a raw socket: it sends exactly the bytes it is given.
class RawClient {
 public:
  explicit RawClient(int port) : fd_(socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  ~RawClient() {
    if (fd_ >= 0) close(fd_);
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  bool connected() const { return fd_ >= 0; }
  // False once the server has closed the connection (or the bytes could not go).
  bool send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Whether the server has answered or closed the connection, without waiting.
  bool answered() const { return wait_readable(0); }
  // Sends `piece` every `interval` until the server answers or closes, at most `pieces` times;
  // true when it answered (or closed) before the last piece. A slow client.
  bool trickle(const std::string& piece, int pieces, std::chrono::milliseconds interval) {
    for (int i = 0; i < pieces; ++i) {
      if (answered() || !send(piece)) return true;
      std::this_thread::sleep_for(interval);
    }
    return answered();
  }
  // What the server sends within `seconds`: one answer (headers and Content-Length bytes), or all
  // up to its closing the connection.
  std::string read_answer(double seconds = 30) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    std::string out;
    char buf[4096];
    while (!complete(out)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !wait_readable(static_cast<int>(left.count()))) break;
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  // True when the server closes the connection within `seconds` (reading and dropping what it sends).
  bool closed_within(double seconds = 30) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    char buf[4096];
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !wait_readable(static_cast<int>(left.count()))) return false;
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return true;
    }
  }

  // "HTTP/1.1 413 Payload Too Large..." -> 413; 0 when there is no status line.
  static int status_of(const std::string& answer) {
    if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
    return std::atoi(answer.substr(9, 3).c_str());
  }
  // The body of an answer (after the blank line).
  static std::string body_of(const std::string& answer) {
    const std::size_t end = answer.find("\r\n\r\n");
    return end == std::string::npos ? std::string() : answer.substr(end + 4);
  }

 private:
  bool wait_readable(int ms) const {
    pollfd p{fd_, POLLIN, 0};
    return poll(&p, 1, ms) > 0;
  }
  static bool complete(const std::string& answer) {
    const std::size_t end = answer.find("\r\n\r\n");
    if (end == std::string::npos) return false;
    const std::size_t at = answer.find("Content-Length: ");
    if (at == std::string::npos || at > end) return false;  // read to the close
    return answer.size() >= end + 4 + std::stoul(answer.substr(at + 16));
  }
  int fd_;
};

// Sends raw bytes (no client-side normalisation of the path) and returns the answer.
inline std::string raw_request(int port, const std::string& request) {
  RawClient c(port);
  if (!c.connected() || !c.send(request)) return {};
  return c.read_answer();
}

class Serve : public ::testing::Test {
 protected:
  using json = nlohmann::json;

  void start(server::ServerOptions options = {}, const Vec3d& origin = Vec3d::Zero()) {
    options.port = 0;
    server_ = std::make_unique<server::Server>(plane_cloud(origin), "plane.xyz", options);
    server_->start();
    port_ = server_->port();
  }
  void TearDown() override {
    if (server_) {
      // Whatever a test sent, the server still answers.
      auto r = client().Get("/api/info");
      ASSERT_TRUE(r) << "server stopped answering";
      EXPECT_EQ(r->status, 200);
      server_->stop();
      server_.reset();
    }
  }
  // A client that carries the run's token, as the page does.
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(30);
    if (!server_->token().empty()) c.set_bearer_token_auth(server_->token());
    return c;
  }
  // The lines a raw request needs: Host and the token.
  std::string host_and_token() const {
    return "Host: 127.0.0.1:" + std::to_string(port_) + "\r\nAuthorization: Bearer " + server_->token() + "\r\n";
  }
  httplib::Result post(const std::string& path, const std::string& body) const {
    return client().Post(path.c_str(), body, kJsonType.c_str());
  }
  httplib::Result put(const std::string& path, const std::string& body) const {
    return client().Put(path.c_str(), body, kJsonType.c_str());
  }
  static json body(const httplib::Result& r) { return json::parse(r->body); }
  // Asserts a JSON error with `status` whose path is `pointer` (when given) and whose message
  // holds `words` (when given).
  static void expect_error(const httplib::Result& r, int status, const std::string& pointer = "",
                           const std::string& words = "") {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, status) << r->body;
    expect_error_body(r->body, pointer, words);
  }
  static void expect_error_body(const std::string& text, const std::string& pointer = "", const std::string& words = "") {
    const json j = json::parse(text, nullptr, false);
    ASSERT_TRUE(j.is_object() && j.contains("error")) << text;
    if (!pointer.empty()) {
      EXPECT_EQ(j.value("path", ""), pointer) << text;
    }
    if (!words.empty()) {
      EXPECT_NE(j["error"].get<std::string>().find(words), std::string::npos) << text;
    }
  }
  std::unique_ptr<server::Server> server_;
  int port_ = 0;
};

}  // namespace cloudcurves::test
