// What `cloudcurves serve` bounds (apps/server/request_body.h, request_form.h, connection_guard.h):
// bodies of every framing, bodies where none is read, slow and numerous clients. Each hostile
// client here keeps sending, so that only the bound under test can end its request; the waits
// are generous "does not hang" limits (30 s) against bounds of a second or less.
#include "support/serve_fixture.h"

#include <zlib.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

using namespace cloudcurves::test;
namespace srv = cloudcurves::server;
using namespace std::chrono_literals;

namespace {

std::string chunk(const std::string& data) {
  char size[32];
  std::snprintf(size, sizeof size, "%zx\r\n", data.size());
  return size + data + "\r\n";
}

std::string gzip(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY);  // +16: gzip framing
  std::string out(deflateBound(&z, data.size()) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

// Slow clients: sends `piece` to each client every `interval` until destroyed.
class Drip {
 public:
  Drip(std::vector<RawClient*> clients, std::string piece, std::chrono::milliseconds interval)
      : thread_([this, clients, piece, interval] {
          while (!stop_) {
            for (RawClient* c : clients) c->send(piece);
            std::this_thread::sleep_for(interval);
          }
        }) {}
  ~Drip() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

TEST_F(Serve, AChunkedBodyOverTheLimitGets413AtOnce) {
  srv::ServerOptions o;
  o.max_body_bytes = 64 * 1024;
  start(o);
  RawClient c(port_);
  ASSERT_TRUE(c.send("POST /api/curves HTTP/1.1\r\n" + host_and_token() +
                     "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n" + chunk("{\"vertices\": [")));
  // 4 KiB chunks of spaces, valid JSON so far, one every 20 ms and never an end: only the limit
  // (passed at the 17th) can stop the server reading.
  EXPECT_TRUE(c.trickle(chunk(std::string(4096, ' ')), 1500, 20ms)) << "the server read on past the limit";
  const std::string answer = c.read_answer();
  EXPECT_EQ(RawClient::status_of(answer), 413) << answer;
  expect_error_body(RawClient::body_of(answer), "", "too large");
  EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
  EXPECT_TRUE(c.closed_within()) << "the rest of the body is never read: the connection must close";
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);
}

TEST_F(Serve, ASizedBodyOverTheLimitGets413BeforeItIsSent) {
  srv::ServerOptions o;
  o.max_body_bytes = 64 * 1024;
  start(o);
  RawClient c(port_);
  ASSERT_TRUE(c.send("PUT /api/design HTTP/1.1\r\n" + host_and_token() +
                     "Content-Type: application/json\r\nContent-Length: 100000000\r\n\r\n"));
  EXPECT_TRUE(c.trickle(std::string(1000, ' '), 1500, 20ms)) << "the server waited for the 100 MB";
  const std::string answer = c.read_answer();
  EXPECT_EQ(RawClient::status_of(answer), 413) << answer;
  EXPECT_TRUE(c.closed_within());
  // The same asked with Expect: 100-continue is refused before the client sends anything.
  RawClient asking(port_);
  ASSERT_TRUE(asking.send("PUT /api/design HTTP/1.1\r\n" + host_and_token() +
                          "Content-Type: application/json\r\nContent-Length: 100000000\r\nExpect: 100-continue\r\n\r\n"));
  EXPECT_EQ(RawClient::status_of(asking.read_answer()), 413);
}

TEST_F(Serve, RefusesCompressedBodies) {
  // A compressed body can unpack to far more than its length says (the limit counts bytes as
  // they arrive, but nothing here needs compression).
  start();
  std::string bomb = "{\"vertices\": [" + std::string(1 << 20, ' ') + "]}";
  httplib::Headers h = {{"Content-Encoding", "gzip"}};
  expect_error(client().Post("/api/curves", h, gzip(bomb), kJsonType.c_str()), 415, "", "compressed");
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);
}

TEST_F(Serve, ReadsBodiesOnlyWhereTheApiTakesThem) {
  start();
  const std::string json_chunked = "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n";
  // A body sent to no endpoint, or with a method the API has not, is refused unread.
  for (const std::string line : {"POST /api/nothing-here HTTP/1.1\r\n", "PUT /index.html HTTP/1.1\r\n",
                                 "PATCH /api/curves/c1 HTTP/1.1\r\n", "PRI /api/curves HTTP/1.1\r\n"}) {
    RawClient c(port_);
    ASSERT_TRUE(c.send(line + host_and_token() + json_chunked));
    EXPECT_TRUE(c.trickle(chunk(std::string(4096, ' ')), 1500, 20ms)) << line << ": the server read the body";
    const int status = RawClient::status_of(c.read_answer());
    EXPECT_TRUE(status == 404 || status == 405) << line << ": " << status;
    EXPECT_TRUE(c.closed_within()) << line;
  }
  // GET and DELETE take no body: it would be read as the next request.
  for (const std::string line : {"GET /api/info HTTP/1.1\r\n", "DELETE /api/curves/c1 HTTP/1.1\r\n"}) {
    const std::string answer = raw_request(port_, line + host_and_token() + "Content-Length: 5\r\n\r\nhello");
    EXPECT_EQ(RawClient::status_of(answer), 400) << line << answer;
  }
  // A POST without a length would be read until the client closes.
  RawClient unsized(port_);
  ASSERT_TRUE(unsized.send("POST /api/curves HTTP/1.1\r\n" + host_and_token() + "Content-Type: application/json\r\n\r\n"));
  EXPECT_TRUE(unsized.trickle(" ", 1500, 20ms));
  EXPECT_EQ(RawClient::status_of(unsized.read_answer()), 411);
  // Framings that two readers could take differently.
  for (const std::string framing : {"Content-Length: 2\r\nContent-Length: 3\r\n", "Content-Length: 2, 2\r\n",
                                    "Transfer-Encoding: gzip, chunked\r\n",
                                    "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n"}) {
    const std::string answer = raw_request(port_, "POST /api/curves HTTP/1.1\r\n" + host_and_token() +
                                                      "Content-Type: application/json\r\n" + framing + "\r\n{}");
    const int status = RawClient::status_of(answer);
    EXPECT_TRUE(status == 400 || status == 501) << framing << answer;
  }
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);
}

TEST_F(Serve, SlowHeadersAreCutAtTheHeaderTimeout) {
  srv::ServerOptions o;
  o.connections.header_timeout_s = 1;
  start(o);
  RawClient c(port_);
  ASSERT_TRUE(c.send("GET /api/info HTTP/1.1\r\n"));
  // A header line every 100 ms keeps every single read short; 300 of them would take 30 s.
  EXPECT_TRUE(c.trickle("X-Slow: 1\r\n", 300, 100ms)) << "the server waited for the headers past the timeout";
  EXPECT_TRUE(c.closed_within());
}

TEST_F(Serve, EndlessHeadersAreCutAtTheHeaderLimit) {
  start();
  RawClient c(port_);
  ASSERT_TRUE(c.send("GET /api/info HTTP/1.1\r\n"));
  // 100-byte header lines, 200 at a time, up to 3 MB: the limit is 64 KiB.
  std::string lines;
  for (int i = 0; i < 200; ++i) lines += "X-Filler: " + std::string(88, 'a') + "\r\n";
  EXPECT_TRUE(c.trickle(lines, 150, 1ms)) << "the server read on past the header limit";
  EXPECT_TRUE(c.closed_within());
}

TEST_F(Serve, SlowClientsCannotTakeEveryThread) {
  srv::ServerOptions o;
  o.connections.threads = 4;
  o.connections.header_timeout_s = 600;  // only making room can free a thread in this test
  start(o);
  // 40 clients (more than the default 32 threads) each sending a header line every 200 ms.
  std::vector<std::unique_ptr<RawClient>> slow;
  std::vector<RawClient*> raw;
  for (int i = 0; i < 40; ++i) {
    slow.push_back(std::make_unique<RawClient>(port_));
    ASSERT_TRUE(slow.back()->send("GET /api/info HTTP/1.1\r\n"));
    raw.push_back(slow.back().get());
  }
  Drip drip(raw, "X-Slow: 1\r\n", 200ms);
  std::this_thread::sleep_for(500ms);  // let them take the threads
  // A normal request is answered all the same, and again.
  for (int i = 0; i < 3; ++i) {
    const auto r = client().Get("/api/info");
    ASSERT_TRUE(r) << "no answer while slow clients hold the connections";
    EXPECT_EQ(r->status, 200);
  }
}

TEST_F(Serve, AClientHoldsAtMostItsShareOfConnections) {
  srv::ServerOptions o;
  o.connections.max_connections_per_client = 2;
  o.connections.header_timeout_s = 600;
  start(o);
  RawClient a(port_), b(port_);
  // Each answered once (so it is surely open), then slow in its next request, a before b.
  for (RawClient* c : {&a, &b}) {
    ASSERT_TRUE(c->send("GET /api/info HTTP/1.1\r\n" + host_and_token() + "\r\n"));
    ASSERT_EQ(RawClient::status_of(c->read_answer()), 200);
    ASSERT_TRUE(c->send("GET /api/info HTTP/1.1\r\n"));
    std::this_thread::sleep_for(50ms);
  }
  Drip drip({&a, &b}, "X-Slow: 1\r\n", 200ms);
  // A third connection from the same address is served, in place of the one waiting longest.
  const auto r = client().Get("/api/info");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(a.closed_within()) << "the oldest waiting connection stayed open";
}
