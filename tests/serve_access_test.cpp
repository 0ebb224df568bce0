// Who may use `cloudcurves serve` (apps/server/access.h): the server's own Host names only (DNS
// rebinding), the run's token on every API call, no foreign Origin on changes.
#include <cloudcurves/core/error.h>

#include "support/serve_fixture.h"

#include <cstring>
#include <set>
#include <vector>

using namespace cloudcurves::test;
namespace srv = cloudcurves::server;

TEST_F(Serve, AnswersOnlyItsOwnHostNamesAndPort) {
  start();
  auto c = client();
  const std::string port = std::to_string(port_);
  // A rebinding page's name resolves to 127.0.0.1 but is still its own name; so is every name
  // that merely begins like a loopback address, and the right name on another port.
  for (const std::string& host : std::vector<std::string>{"evil.example:" + port, "attacker.test", "127.0.0.1.evil.example:" + port,
                                 "127.0.0.1.nip.io:" + port, "127.1:" + port, "localhost.:" + port,
                                 "localhost.evil.example:" + port, "[::1].evil.example:" + port, "127.0.0.2:" + port,
                                 "127.0.0.1:" + std::to_string(port_ + 1), "127.0.0.1", "127.0.0.1:" + port + "x", ""}) {
    expect_error(c.Get("/api/info", {{"Host", host}}), 403, "", "Host");
    expect_error(c.Get("/", {{"Host", host}}), 403);  // the page too
    expect_error(c.Post("/api/curves", {{"Host", host}}, "{}", kJsonType.c_str()), 403);
  }
  for (const std::string& host :
       std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port, "LocalHost:" + port, "[::1]:" + port}) {
    const auto r = c.Get("/api/info", {{"Host", host}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << host << ": " << r->body;
  }
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);  // nothing was created
}

TEST_F(Serve, RefusesChangesFromAnotherOrigin) {
  start();
  auto c = client();
  expect_error(c.Post("/api/curves", {{"Origin", "http://evil.example"}}, "{}", kJsonType.c_str()), 403, "", "cross-origin");
  expect_error(c.Post("/api/curves", {{"Origin", "null"}}, "{}", kJsonType.c_str()), 403, "", "cross-origin");
  expect_error(c.Delete("/api/curves/c1", {{"Origin", "http://127.0.0.1.evil.example:" + std::to_string(port_)}}), 403);
  const std::string self = "http://127.0.0.1:" + std::to_string(port_);
  EXPECT_EQ(c.Post("/api/curves", {{"Origin", self}}, "{}", kJsonType.c_str())->status, 201);
}

TEST_F(Serve, EveryApiCallNeedsTheRunsToken) {
  start();
  const std::string token = server_->token();
  ASSERT_EQ(token.size(), 48u);
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/?token=" + token);
  httplib::Client anonymous("127.0.0.1", port_);
  anonymous.set_read_timeout(30);
  // Without it: 401 naming what is missing; with a wrong one: 403. Reads and changes alike.
  for (const char* path : {"/api/info", "/api/points", "/api/curves", "/api/design", "/api/export?format=obj",
                           "/api/features", "/api/field?name=curvature", "/api/nothing-here"}) {
    const auto r = anonymous.Get(path);
    expect_error(r, 401, "", "token");
    EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"cloudcurves\"") << path;
    expect_error(anonymous.Get(path, {{"Authorization", "Bearer " + token + "0"}}), 403, "", "wrong token");
    expect_error(anonymous.Get((std::string(path) + (std::strchr(path, '?') ? "&" : "?") + "token=x").c_str()), 403);
  }
  expect_error(anonymous.Post("/api/curves", "{}", kJsonType.c_str()), 401);
  expect_error(anonymous.Put("/api/design", R"({"polylines": []})", kJsonType.c_str()), 401);
  expect_error(anonymous.Delete("/api/curves/c1"), 401);
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);  // nothing was created
  // The query parameter of the printed address works as the header does, for downloads too.
  EXPECT_EQ(anonymous.Get(("/api/info?token=" + token).c_str())->status, 200);
  EXPECT_EQ(anonymous.Get("/api/info", {{"Authorization", "bearer " + token}})->status, 200);
  // The page's files hold no data and need no token (the page reads it from its own address).
  EXPECT_EQ(anonymous.Get("/")->status, 200);
}

TEST(ServeToken, DiffersFromRunToRun) {
  std::set<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    srv::ServerOptions o;
    o.port = 0;
    srv::Server s(plane_cloud(), "plane.xyz", o);
    EXPECT_TRUE(seen.insert(s.token()).second) << s.token();
    EXPECT_EQ(s.token().find_first_not_of("0123456789abcdef"), std::string::npos) << s.token();
  }
}

TEST_F(Serve, TheTokenCanBeFixedOrTurnedOff) {
  srv::ServerOptions o;
  o.token = "my-script.token_1~";
  start(o);
  EXPECT_EQ(server_->token(), "my-script.token_1~");
  EXPECT_EQ(client().Get("/api/info")->status, 200);
  httplib::Client anonymous("127.0.0.1", port_);
  expect_error(anonymous.Get("/api/info"), 401);
  server_.reset();

  o.require_token = false;
  start(o);
  EXPECT_EQ(server_->token(), "");
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/");
  httplib::Client open("127.0.0.1", port_);
  EXPECT_EQ(open.Get("/api/info")->status, 200);
  expect_error(open.Get("/api/info", {{"Host", "127.0.0.1.evil.example:" + std::to_string(port_)}}), 403);

  for (const char* bad : {"has space", "a/b", "a?b", "tok&en", "\xc3\xa9"}) {
    srv::ServerOptions b;
    b.token = bad;
    EXPECT_THROW(srv::Server(plane_cloud(), "plane.xyz", b), cloudcurves::Error) << bad;
  }
}
