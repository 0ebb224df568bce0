// `cloudcurves serve` through its HTTP API, in process on an ephemeral port: every endpoint with
// valid and invalid requests, size limits, path traversal, Host/Origin checks, concurrency of
// several clients and a long feature job that must not block other requests. What the server
// refuses and bounds (docs/reliability.md, "The local server") is in serve_access_test.cpp,
// serve_limits_test.cpp and serve_requests_test.cpp.
#include <cloudcurves/core/error.h>
#include "support/analytic.h"

#include "support/serve_fixture.h"

#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <condition_variable>
#include <future>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

using nlohmann::json;
namespace srv = cloudcurves::server;
using namespace cloudcurves::test;

namespace {

const char* kCurve = R"({"vertices": [[10, 10, 5], [50, 30, 5], [90, 20, 5]], "direction": [0, 0, -1]})";

}  // namespace

TEST_F(Serve, InfoAndPointBuffers) {
  start();
  auto r = client().Get("/api/info");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), kJsonType);
  const json info = body(r);
  EXPECT_EQ(info["points"], 101 * 101);
  EXPECT_EQ(info["name"], "plane.xyz");
  EXPECT_NEAR(info["spacing"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(info["bbox"]["max"], json({100.0, 100.0, 0.0}));
  EXPECT_TRUE(info["features"]["available"].get<bool>());  // this build has Part B

  r = client().Get("/api/points");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->body.size(), 12u * 101 * 101);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/octet-stream");
  r = client().Get("/api/points?max=100");
  ASSERT_EQ(r->status, 200);
  ASSERT_EQ(r->body.size(), 1200u);
  EXPECT_EQ(r->get_header_value("X-Point-Count"), "100");
  EXPECT_EQ(r->get_header_value("X-Total-Points"), "10201");
  // Decimated points are cloud points: on the plane, on the grid.
  const float* p = reinterpret_cast<const float*>(r->body.data());
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(p[3 * i + 2], 0.f);
    EXPECT_EQ(p[3 * i], std::round(p[3 * i]));
  }
  expect_error(client().Get("/api/points?max=0"), 400, "", "max");
  expect_error(client().Get("/api/points?max=12abc"), 400, "", "max");
  expect_error(client().Get("/api/points?max=-5"), 400);
  expect_error(client().Get("/api/colours"), 404, "", "no colours");
  expect_error(client().Get("/api/field?name=k1"), 404, "", "k1");
}

TEST_F(Serve, ProjectsRaysWithTheCliContract) {
  start({}, {1000, 2000, 0});  // world coordinates in and out
  const auto r = post("/api/project", R"({"rays": [{"p": [1030.5, 2040.25, 7], "n": [0, 0, -2]},
                                                   {"p": [1010, 2010, 5], "n": [1, 0, 0]}]})");
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = body(r);
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][0]["status"], "converged");
  EXPECT_NEAR(j["points"][0]["p"][0].get<double>(), 1030.5, 1e-6);
  EXPECT_NEAR(j["points"][0]["p"][1].get<double>(), 2040.25, 1e-6);
  EXPECT_NEAR(j["points"][0]["p"][2].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j["points"][1]["status"], "miss");  // parallel to the plane, 5 above it
  EXPECT_TRUE(j["points"][1]["p"].is_null());
  EXPECT_EQ(j["method"], "robust");
  EXPECT_FALSE(j.contains("rays"));
}

TEST_F(Serve, ProjectsCameraClicks) {
  start();
  // An orthographic camera at (50, 50, 100) looking down -z (y up), 100 x 100 units on 200 x 200 px,
  // near 1, far 200: pixel (100, 100) is the centre, pixel (150, 50) is 25 right and 25 up.
  json camera = {{"view", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -50, -50, -100, 1}},
                 {"projection", {0.02, 0, 0, 0, 0, 0.02, 0, 0, 0, 0, -2.0 / 199, 0, 0, 0, -201.0 / 199, 1}},
                 {"viewport", {0, 0, 200, 200}}};
  const auto r = post("/api/project", json{{"camera", camera}, {"pixels", {{100, 100}, {150, 50}}}}.dump());
  ASSERT_EQ(r->status, 200) << r->body;
  const json j = body(r);
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_NEAR(j["points"][0]["p"][0].get<double>(), 50, 1e-6);
  EXPECT_NEAR(j["points"][0]["p"][1].get<double>(), 50, 1e-6);
  EXPECT_NEAR(j["points"][1]["p"][0].get<double>(), 75, 1e-6);
  EXPECT_NEAR(j["points"][1]["p"][1].get<double>(), 75, 1e-6);
  ASSERT_EQ(j["rays"].size(), 2u);
  EXPECT_NEAR(j["rays"][0]["p"][2].get<double>(), 99, 1e-6);  // on the near plane
  EXPECT_NEAR(j["rays"][0]["n"][2].get<double>(), -1, 1e-9);
  // Faults name their JSON path.
  camera["viewport"] = {0, 0, 0, 200};
  expect_error(post("/api/project", json{{"camera", camera}, {"pixels", {{1, 1}}}}.dump()), 400, "/pixels/0", "viewport");
  expect_error(post("/api/project", R"({"camera": {"view": [1]}, "pixels": [[1, 1]]})"), 400, "/camera/view", "16");
  expect_error(post("/api/project", R"({"camera": {}, "pixels": [[1]]})"), 400, "/camera", "view");
}

TEST_F(Serve, CurveLifecycle) {
  start();
  auto r = post("/api/curves", kCurve);
  ASSERT_EQ(r->status, 201) << r->body;
  json c = body(r);
  const std::string id = c["id"];
  EXPECT_EQ(id, "c1");
  EXPECT_EQ(c["status"], "complete");
  EXPECT_EQ(c["mode"], "smooth-spline");
  EXPECT_EQ(c["gamma"], 0.5);
  EXPECT_GE(c["points"].size(), 10u);
  for (const auto& p : c["points"]) EXPECT_NEAR(p[2].get<double>(), 0.0, 1e-6) << p;  // on the plane
  ASSERT_EQ(c["handles"].size(), 3u);
  EXPECT_NEAR(c["handles"][1][0].get<double>(), 50, 1e-6);
  EXPECT_NEAR(c["handles"][1][2].get<double>(), 0, 1e-6);
  EXPECT_EQ(c["directions"].size(), 3u);  // one direction became one per vertex
  EXPECT_GT(c["length"].get<double>(), 80.0);
  const std::uint64_t rev1 = c["revision"];

  r = put("/api/curves/" + id, R"({"vertices": [[10, 10, 5], [90, 20, 5]], "directions": [[0, 0, -1], [0, 0, -1]],
                                   "mode": "explicit", "gamma": 1, "degree": 2, "method": "paper"})");
  ASSERT_EQ(r->status, 200) << r->body;
  c = body(r);
  EXPECT_GT(c["revision"].get<std::uint64_t>(), rev1);
  EXPECT_EQ(c["mode"], "explicit");
  EXPECT_EQ(c["method"], "paper");
  EXPECT_EQ(c["vertices"].size(), 2u);
  EXPECT_NEAR(c["length"].get<double>(), std::hypot(80.0, 10.0), 1e-3);  // straight on a plane

  r = client().Get(("/api/curves/" + id).c_str());
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(body(r)["revision"], c["revision"]);
  r = client().Get("/api/curves");
  ASSERT_EQ(body(r)["curves"].size(), 1u);

  // The design is a DESIGN.json of `cloudcurves draw`, with the curve's parameters.
  r = client().Get("/api/design");
  const json design = body(r);
  ASSERT_EQ(design["polylines"].size(), 1u);
  EXPECT_EQ(design["polylines"][0]["id"], id);
  EXPECT_EQ(design["polylines"][0]["mode"], "explicit");
  EXPECT_EQ(design["polylines"][0]["degree"], 2);

  r = client().Delete(("/api/curves/" + id).c_str());
  ASSERT_EQ(r->status, 200);
  expect_error(client().Get(("/api/curves/" + id).c_str()), 404, "", id);
  expect_error(put("/api/curves/" + id, kCurve), 404);
  expect_error(client().Delete(("/api/curves/" + id).c_str()), 404);
  expect_error(client().Get("/api/curves/nope"), 404, "", "nope");
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);
}

TEST_F(Serve, IncompleteAndNamedCurves) {
  start();
  auto r = post("/api/curves", R"({"id": "topline", "vertices": [[20, 20, 3]], "directions": [[0, 0, -1]]})");
  ASSERT_EQ(r->status, 201) << r->body;
  json c = body(r);
  EXPECT_EQ(c["id"], "topline");
  EXPECT_EQ(c["status"], "incomplete");
  EXPECT_TRUE(c["points"].empty());
  ASSERT_EQ(c["handles"].size(), 1u);
  EXPECT_NEAR(c["handles"][0][2].get<double>(), 0, 1e-6);
  r = post("/api/curves", "{}");  // an empty curve, named by the server
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["id"], "c1");
  expect_error(post("/api/curves", R"({"id": "topline"})"), 409, "/id");
  expect_error(post("/api/curves", R"({"id": "../etc"})"), 400, "/id");
  expect_error(put("/api/curves/topline", R"({"id": "other"})"), 400, "/id");
  // A curve that misses the cloud is stored and says so.
  r = post("/api/curves", R"({"vertices": [[200, 200, 5], [300, 200, 5]], "direction": [0, 0, -1]})");
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["status"], "failed");
  EXPECT_TRUE(body(r)["handles"][0].is_null());
}

TEST_F(Serve, BadRequestsGet4xxWithTheJsonPath) {
  start();
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3], )"), 400, "", "invalid JSON");
  expect_error(post("/api/curves", R"({"vertices": [[1, NaN, 3]], "direction": [0, 0, -1]})"), 400, "", "invalid JSON");
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 1e999]], "direction": [0, 0, -1]})"), 400, "", "out of range");
  expect_error(post("/api/curves", R"({"vertices": [[1, "x", 3]], "direction": [0, 0, -1]})"), 400, "/vertices/0/1");
  expect_error(post("/api/curves", R"({"vertices": [[1, 2]], "direction": [0, 0, -1]})"), 400, "/vertices/0");
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3]], "direction": [0, 0, 0]})"), 400, "/direction", "zero");
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3], [4, 5, 6]], "directions": [[0, 0, 1]]})"), 400,
               "/directions");
  expect_error(post("/api/curves", R"({"gamma": 1.5})"), 400, "/gamma");
  expect_error(post("/api/curves", R"({"gamma": "0.5"})"), 400, "/gamma");
  expect_error(post("/api/curves", R"({"mode": "wiggly"})"), 400, "/mode", "wiggly");
  expect_error(post("/api/curves", R"({"degree": 0})"), 400, "/degree");
  expect_error(post("/api/curves", R"({"method": "magic"})"), 400, "/method");
  expect_error(post("/api/curves", R"([1, 2, 3])"), 400, "", "expected an object");
  EXPECT_EQ(body(post("/api/curves", R"([1, 2, 3])"))["path"], "");  // the whole body
  expect_error(post("/api/curves", R"({"pixels": [[1, 1]]})"), 400, "/pixels", "camera");
  // The library refuses a design: 422 with its message.
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3], [1, 2, 3]], "direction": [0, 0, -1]})"), 422,
               "/vertices");
  expect_error(post("/api/project", R"({"rays": [{"p": [1, 2, 3], "n": [0, 0, 0]}]})"), 400, "/rays/0/n");
  expect_error(post("/api/project", R"({"rays": [{"p": [1, 2, 3]}]})"), 400, "/rays/0", "\"n\"");
  expect_error(post("/api/project", R"({"rays": [], "method": "fast"})"), 400, "/method");
  // Not JSON at all, or with another content type (what a cross-site form would send).
  const auto r = client().Post("/api/curves", kCurve, "text/plain");
  expect_error(r, 415);
  expect_error(client().Post("/api/curves", "", kJsonType.c_str()), 400, "", "invalid JSON");
  expect_error(client().Get("/api/nothing-here"), 404);
  expect_error(client().Delete("/api/info"), 404);
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);  // nothing was stored
}

TEST_F(Serve, LimitsOnBodiesRaysVerticesAndCurves) {
  srv::ServerOptions o;
  o.max_body_bytes = 64 * 1024;
  o.max_rays = 10;
  o.max_vertices = 5;
  o.max_curves = 2;
  start(o);
  std::string big = R"({"vertices": [)";
  for (int i = 0; i < 20000; ++i) big += "[1, 2, 3],";
  big += R"([1, 2, 3]], "direction": [0, 0, -1]})";
  ASSERT_GT(big.size(), o.max_body_bytes);
  const auto r = post("/api/curves", big);
  // Refused from its Content-Length, before the body is read.
  ASSERT_TRUE(r) << "no answer to an oversized body";
  expect_error(r, 413, "", "too large");
  json rays = json::array();
  for (int i = 0; i < 11; ++i) rays.push_back({{"p", {1, 1, 1}}, {"n", {0, 0, -1}}});
  expect_error(post("/api/project", json{{"rays", rays}}.dump()), 413, "/rays");
  expect_error(post("/api/curves", R"({"vertices": [[1,1,1],[2,1,1],[3,1,1],[4,1,1],[5,1,1],[6,1,1]], "direction": [0,0,-1]})"),
               400, "/vertices", "at most 5");
  ASSERT_EQ(post("/api/curves", "{}")->status, 201);
  ASSERT_EQ(post("/api/curves", "{}")->status, 201);
  expect_error(post("/api/curves", "{}"), 413, "", "at most 2 curves");
}

TEST_F(Serve, DesignSaveAndLoad) {
  start();
  ASSERT_EQ(post("/api/curves", kCurve)->status, 201);
  ASSERT_EQ(post("/api/curves", R"({"id": "b", "vertices": [[5, 80, 2], [60, 85, 2]], "direction": [0, 0, -1],
                                    "mode": "subdivide", "gamma": 0.25})")->status, 201);
  const json design = body(client().Get("/api/design"));
  ASSERT_EQ(design["polylines"].size(), 2u);
  // Load it back over a changed store: the same curves, drawn again.
  ASSERT_EQ(client().Delete("/api/curves/b")->status, 200);
  auto r = put("/api/design", design.dump());
  ASSERT_EQ(r->status, 200) << r->body;
  json curves = body(r)["curves"];
  ASSERT_EQ(curves.size(), 2u);
  EXPECT_EQ(curves[1]["id"], "b");
  EXPECT_EQ(curves[1]["mode"], "subdivide");
  EXPECT_EQ(curves[1]["gamma"], 0.25);
  EXPECT_EQ(curves[1]["status"], "complete");
  // A DESIGN.json of the CLI with a top-level camera and pixel polylines loads too.
  const json cli_design = {
      {"camera",
       {{"view", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -50, -50, -100, 1}},
        {"projection", {0.02, 0, 0, 0, 0, 0.02, 0, 0, 0, 0, -2.0 / 199, 0, 0, 0, -201.0 / 199, 1}},
        {"viewport", {0, 0, 200, 200}}}},
      {"polylines", {{{"id", "px"}, {"pixels", {{20, 100}, {100, 120}, {180, 100}}}}}}};
  r = put("/api/design", cli_design.dump());
  ASSERT_EQ(r->status, 200) << r->body;
  curves = body(r)["curves"];
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_EQ(curves[0]["status"], "complete");
  EXPECT_NEAR(curves[0]["handles"][0][0].get<double>(), 10, 1e-6);
  // A bad polyline refuses the whole design, and the store keeps what it had.
  r = put("/api/design", R"({"polylines": [{"vertices": [[1, 1, 1]], "direction": [0, 0, -1]},
                                           {"vertices": [[1, 1, 1], [true, 1, 1]], "direction": [0, 0, -1]}]})");
  expect_error(r, 400, "/polylines/1/vertices/1/0");
  r = put("/api/design", R"({"polylines": [{"id": "x"}, {"id": "x"}]})");
  expect_error(r, 400, "/polylines/1/id");
  const json now = body(client().Get("/api/curves"));
  ASSERT_EQ(now["curves"].size(), 1u);
  EXPECT_EQ(now["curves"][0]["id"], "px");
}

TEST_F(Serve, ExportsEveryFormat) {
  start({}, {1000, 0, 0});
  expect_error(client().Get("/api/export?format=obj"), 409, "", "nothing to export");
  ASSERT_EQ(post("/api/curves", R"({"vertices": [[1010, 10, 5], [1050, 30, 5], [1090, 20, 5]], "direction": [0, 0, -1]})")
                ->status,
            201);
  ASSERT_EQ(post("/api/curves", "{}")->status, 201);  // no points yet: left out
  const json c = body(client().Get("/api/curves/c1"));
  auto r = client().Get("/api/export?format=obj");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Disposition"), "attachment; filename=\"curves.obj\"");
  std::size_t v = 0, l = 0;
  std::istringstream lines(r->body);
  std::string line;
  double first_x = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("v ", 0) == 0 && v++ == 0) first_x = std::stod(line.substr(2));
    if (line.rfind("l ", 0) == 0) ++l;
  }
  EXPECT_EQ(v, c["points"].size());
  EXPECT_EQ(l, 1u);
  EXPECT_NEAR(first_x, 1010, 1e-3);  // world coordinates
  r = client().Get("/api/export?format=json");
  ASSERT_EQ(r->status, 200);
  const json j = body(r);
  ASSERT_EQ(j["curves"].size(), 1u);
  EXPECT_EQ(j["curves"][0]["id"], "c1");
  EXPECT_EQ(j["cloud"], "plane.xyz");
  r = client().Get("/api/export?format=svg");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_NE(r->body.find("<polyline"), std::string::npos);
  r = client().Get("/api/export?format=dxf");
  ASSERT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("POLYLINE"), std::string::npos);
  r = client().Get("/api/export?format=ply");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->body.rfind("ply\n", 0), 0u);
  expect_error(client().Get("/api/export?format=exe"), 400, "", "exe");
  expect_error(client().Get("/api/export?format=obj&ids=c9"), 404, "", "c9");
  expect_error(client().Get("/api/export?format=obj&ids=c2"), 409);
}

TEST_F(Serve, ServesOnlyTheAssetTable) {
  static const unsigned char index[] = "<html>the app</html>";
  static const unsigned char js[] = "console.log(1)";
  static const srv::Asset assets[] = {{"/index.html", "text/html; charset=utf-8", index, sizeof index - 1},
                                      {"/app.js", "text/javascript; charset=utf-8", js, sizeof js - 1}};
  static const srv::AssetTable table{assets, 2};
  srv::ServerOptions o;
  o.assets = &table;
  start(o);
  auto r = client().Get("/");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "<html>the app</html>");
  r = client().Get("/app.js");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
  for (const char* path : {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2f..%2fetc%2fpasswd",
                           "/api/../../../etc/passwd", "/index.html/../../../../etc/passwd", "//etc/passwd",
                           "/etc/passwd", "/app.js%00.html", "/app.js/", "/APP.JS", "/proc/self/environ",
                           "/api/curves/..%2f..%2fetc%2fpasswd"}) {
    const std::string answer =
        raw_request(port_, std::string("GET ") + path + " HTTP/1.1\r\n" + host_and_token() + "Connection: close\r\n\r\n");
    ASSERT_FALSE(answer.empty()) << path;
    const std::string status_line = answer.substr(0, answer.find("\r\n"));
    EXPECT_TRUE(status_line.find(" 404 ") != std::string::npos || status_line.find(" 400 ") != std::string::npos)
        << path << ": " << status_line;
    EXPECT_EQ(answer.find("root:"), std::string::npos) << path;
    EXPECT_EQ(answer.find("PATH="), std::string::npos) << path;
  }
}

TEST_F(Serve, WithoutAFrontEndServesThePlaceholderPage) {
  static const srv::AssetTable empty{};
  srv::ServerOptions o;
  o.assets = &empty;
  start(o);
  auto r = client().Get("/");
  ASSERT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("cloudcurves-fallback-page"), std::string::npos);
  EXPECT_NE(r->body.find("scripts/web.sh"), std::string::npos);
  expect_error(client().Get("/app.js"), 404);
  EXPECT_EQ(client().Get("/api/info")->status, 200);
}

TEST_F(Serve, FeatureEndpointsAnswer501WithoutABackend) {
  srv::ServerOptions options;
  options.features = [](const cloudcurves::Cloud&, const cloudcurves::KdTree&) {
    return std::unique_ptr<srv::FeatureBackend>();
  };
  start(options);
  expect_error(client().Get("/api/features"), 501, "", "not available");
  expect_error(post("/api/features", R"({"sigma": 0.3})"), 501, "", "not available");
  expect_error(client().Get("/api/features/jobs/1"), 501);
  expect_error(client().Get("/api/features/lines.json"), 501);
}

TEST_F(Serve, SeveralClientsAtOnce) {
  start();
  constexpr int kThreads = 8, kUpdates = 12;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      auto c = client();
      const std::string id = "t" + std::to_string(t);
      const double y = 5 + 10 * t;
      const std::string design = R"("vertices": [[5, )" + std::to_string(y) + R"(, 4], [50, )" + std::to_string(y + 3) +
                                 R"(, 4], [95, )" + std::to_string(y) + R"(, 4]], "direction": [0, 0, -1])";
      auto r = c.Post("/api/curves", "{\"id\": \"" + id + "\", " + design + "}", kJsonType.c_str());
      if (!r || r->status != 201) ++failures;
      for (int k = 0; k < kUpdates; ++k) {
        const double gamma = (k + 1.0) / kUpdates;
        r = c.Put(("/api/curves/" + id).c_str(), "{" + design + ", \"gamma\": " + std::to_string(gamma) + "}",
                  kJsonType.c_str());
        if (!r || r->status != 200) ++failures;
        r = c.Get(k % 2 ? "/api/curves" : "/api/info");
        if (!r || r->status != 200) ++failures;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures, 0);
  const json list = body(client().Get("/api/curves"));
  ASSERT_EQ(list["curves"].size(), std::size_t(kThreads));
  for (const auto& c : list["curves"]) {
    EXPECT_EQ(c["gamma"], 1.0) << c["id"];
    EXPECT_EQ(c["status"], "complete") << c["id"];
  }
}

TEST_F(Serve, OverlappingUpdatesOfOneCurveKeepTheLatest) {
  start();
  ASSERT_EQ(post("/api/curves", R"({"id": "shared"})")->status, 201);
  std::mutex m;
  std::uint64_t max_revision = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      auto c = client();
      for (int k = 0; k < 10; ++k) {
        const std::string b = R"({"vertices": [[5, 5, 4], [95, )" + std::to_string(10 + t * 10 + k) +
                              R"(, 4]], "direction": [0, 0, -1], "mode": "explicit"})";
        auto r = c.Put("/api/curves/shared", b, kJsonType.c_str());
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200);
        std::lock_guard<std::mutex> lock(m);
        max_revision = std::max(max_revision, json::parse(r->body)["revision"].get<std::uint64_t>());
      }
    });
  for (auto& t : threads) t.join();
  const json c = body(client().Get("/api/curves/shared"));
  EXPECT_EQ(c["revision"].get<std::uint64_t>(), max_revision);
  // The stored drawing belongs to the stored design.
  EXPECT_NEAR(c["points"].back()[1].get<double>(), c["vertices"][1][1].get<double>(), 1e-6);
}

namespace {

// A feature backend that runs until the test releases it (or it is cancelled), reporting progress.
struct GatedBackend : srv::FeatureBackend {
  std::mutex m;
  std::condition_variable cv;
  bool released = false;
  std::atomic<int> started{0};
  srv::FeatureResult extract(const srv::FeatureParams& params, const cloudcurves::ProgressFn& progress,
                             const std::atomic<bool>& cancelled) override {
    ++started;
    progress("slicing", 0.25);
    std::unique_lock<std::mutex> lock(m);
    while (!released && !cancelled) cv.wait_for(lock, std::chrono::milliseconds(5));
    if (params.sigma > 5) throw cloudcurves::Error("sigma too large for this test backend");
    const auto line = [](cloudcurves::FeatureType type, std::vector<cloudcurves::Vec3d> points, double strength) {
      cloudcurves::FeatureLine l;  // the library's line: local frame (the plane's origin is 0)
      l.type = type;
      l.polyline = std::move(points);
      l.mean_curvature = strength;
      return l;
    };
    srv::FeatureResult r;
    r.lines.lines.push_back(line(cloudcurves::FeatureType::ridge, {{10, 10, 0}, {20, 10, 0}, {30, 12, 0}}, params.sigma));
    r.lines.lines.push_back(line(cloudcurves::FeatureType::valley, {{10, 50, 0}, {40, 50, 0}}, -params.sigma));
    r.lines.lines.push_back(line(cloudcurves::FeatureType::ridge, {{5, 5, 0}}, 1));  // too short: not shown
    return r;
  }
  void release() {
    std::lock_guard<std::mutex> lock(m);
    released = true;
    cv.notify_all();
  }
};

}  // namespace

TEST_F(Serve, FeatureJobsRunBesideOtherRequests) {
  auto backend_holder = std::make_shared<GatedBackend*>(nullptr);
  srv::ServerOptions o;
  o.features = [backend_holder](const cloudcurves::Cloud&, const cloudcurves::KdTree&) {
    auto b = std::make_unique<GatedBackend>();
    *backend_holder = b.get();
    return b;
  };
  start(o);
  GatedBackend& backend = **backend_holder;
  EXPECT_TRUE(body(client().Get("/api/info"))["features"]["available"].get<bool>());
  auto r = client().Get("/api/features");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(body(r)["defaults"]["neighbours"], 30);
  expect_error(post("/api/features", R"({"sigma": -1})"), 400, "/sigma");
  expect_error(post("/api/features", R"({"axes": ["w"]})"), 400, "/axes/0");
  expect_error(post("/api/features", R"({"axes": []})"), 400, "/axes");
  expect_error(post("/api/features", R"({"neighbours": 3})"), 400, "/neighbours");

  r = post("/api/features", R"({"sigma": 0.3, "axes": ["x", "z"], "neighbours": 20})");
  ASSERT_EQ(r->status, 202) << r->body;
  const std::uint64_t first = body(r)["job"];
  // While the job runs, every other request is answered.
  for (int i = 0; i < 50 && backend.started == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(backend.started, 1);
  EXPECT_EQ(post("/api/curves", kCurve)->status, 201);
  EXPECT_EQ(client().Get("/api/points?max=10")->status, 200);
  json job;
  for (int i = 0; i < 100; ++i) {
    job = body(client().Get(("/api/features/jobs/" + std::to_string(first)).c_str()));
    if (job["stage"] == "slicing") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(job["state"], "running");
  EXPECT_EQ(job["progress"], 0.25);
  EXPECT_EQ(job["params"]["axes"], json({"x", "z"}));
  EXPECT_EQ(job["params"]["neighbours"], 20);

  // New parameters supersede the running job.
  r = post("/api/features", R"({"sigma": 0.5})");
  ASSERT_EQ(r->status, 202);
  const std::uint64_t second = body(r)["job"];
  EXPECT_GT(second, first);
  backend.release();
  for (int i = 0; i < 300; ++i) {
    job = body(client().Get(("/api/features/jobs/" + std::to_string(second)).c_str()));
    if (job["state"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(body(client().Get(("/api/features/jobs/" + std::to_string(first)).c_str()))["state"], "cancelled");
  ASSERT_EQ(job["state"], "done") << job;
  ASSERT_EQ(job["lines"].size(), 2u);
  EXPECT_EQ(job["lines"][0]["kind"], "ridge");
  EXPECT_EQ(job["lines"][0]["strength"], 0.5);
  EXPECT_EQ(body(client().Get("/api/features"))["latest"], second);
  // The lines are exported beside the curves (lines=0 leaves them out).
  auto count_l = [](const std::string& obj) {
    std::size_t n = 0;
    for (std::size_t p = obj.find("\nl "); p != std::string::npos; p = obj.find("\nl ", p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count_l(client().Get("/api/export?format=obj")->body), 3u);
  EXPECT_EQ(count_l(client().Get("/api/export?format=obj&lines=0")->body), 1u);
  // And as lines.json, every line of the result, with the parameters block.
  const json lines_json = body(client().Get("/api/features/lines.json"));
  EXPECT_EQ(lines_json["lines"].size(), 3u);
  EXPECT_EQ(lines_json["parameters"]["cloud"], "plane.xyz");
  EXPECT_EQ(lines_json["lines"][1]["type"], "valley");
  // A job whose backend throws fails with the message.
  r = post("/api/features", R"({"sigma": 8})");
  const std::uint64_t third = body(r)["job"];
  for (int i = 0; i < 300; ++i) {
    job = body(client().Get(("/api/features/jobs/" + std::to_string(third)).c_str()));
    if (job["state"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(job["state"], "failed");
  EXPECT_NE(job.value("error", "").find("sigma too large"), std::string::npos);
  expect_error(client().Get("/api/features/jobs/999"), 404);
}

TEST(ServeSetup, RefusesAnEmptyCloudAndABusyPort) {
  EXPECT_THROW(srv::Server(cloudcurves::Cloud{}, "empty"), cloudcurves::Error);
  srv::ServerOptions o;
  o.port = 0;
  srv::Server a(plane_cloud(), "a", o);
  a.start();
  o.port = a.port();
  srv::Server b(plane_cloud(), "b", o);
  EXPECT_THROW(b.bind(), cloudcurves::Error);
  EXPECT_EQ(a.url(), "http://127.0.0.1:" + std::to_string(a.port()) + "/?token=" + a.token());
}

TEST(ServeSetup, AStopBeforeListeningIsNotLost) {
  // Ctrl-C while the cloud loads: `serve` stops the server before it listens. That stop was lost
  // (cpp-httplib's does nothing until the server runs) and the server then ran on, deaf to more.
  for (const bool bound : {true, false}) {
    srv::ServerOptions o;
    o.port = 0;
    auto server = std::make_shared<srv::Server>(plane_cloud(), "plane.xyz", o);
    if (bound) server->bind();
    server->stop();
    auto returned = std::make_shared<std::promise<void>>();
    std::future<void> done = returned->get_future();
    std::thread([server, returned] {
      server->listen();
      returned->set_value();
    }).detach();  // detached: if listen() never returns, the test fails instead of hanging
    EXPECT_EQ(done.wait_for(std::chrono::seconds(30)), std::future_status::ready)
        << "listen() ran on after stop() (" << (bound ? "bound" : "not yet bound") << ")";
  }
}

TEST(ServeFeatures, TheLibraryBackendFindsTheEdgesOfABox) {
  // The real backend (estimate_curvature + extract_feature_lines) on a sampled box: ridge lines
  // near its edges, the automatic threshold reported, a second job with a new sigma factor
  // reusing the estimates.
  cloudcurves::sample::SampleOptions o;
  o.points = 20000;
  srv::ServerOptions options;
  options.port = 0;
  srv::Server server(cloudcurves::sample::sample_box(cloudcurves::Vec3d(40, 30, 20), o), "box.ply", options);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  c.set_read_timeout(60);
  c.set_bearer_token_auth(server.token());
  auto run = [&](const std::string& params) {
    auto r = c.Post("/api/features", params, kJsonType.c_str());
    EXPECT_TRUE(r && r->status == 202) << (r ? r->body : "no answer");
    const std::string url = json::parse(r->body)["url"];
    for (int k = 0; k < 600; ++k) {
      auto s = c.Get(url.c_str());
      const json j = json::parse(s->body);
      if (j["state"] != "running") return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return json();
  };
  const json first = run(R"({"axes": "local"})");
  ASSERT_EQ(first["state"], "done") << first.dump();
  EXPECT_GT(first["automatic_sigma"].get<double>(), 0);
  EXPECT_NEAR(first["sigma"].get<double>(), first["automatic_sigma"].get<double>(), 1e-12);
  ASSERT_GE(first["lines"].size(), 3u);
  std::size_t on_edge = 0, total = 0;
  for (const auto& line : first["lines"]) {
    EXPECT_EQ(line["kind"], "ridge");
    for (const auto& p : line["points"]) {
      // On an edge: at least two coordinates at a face (|x| = 20, |y| = 15, |z| = 10), within 1
      // (4 spacings), except where lines round a corner (within 3 of it). At this density (20k
      // points) a closing extension can still cut a short way across a face near a corner: 97%.
      const double ax = std::abs(p[0].get<double>()), ay = std::abs(p[1].get<double>()), az = std::abs(p[2].get<double>());
      const int at_faces = (std::abs(ax - 20) < 1) + (std::abs(ay - 15) < 1) + (std::abs(az - 10) < 1);
      const double to_corner = std::hypot(std::hypot(ax - 20, ay - 15), az - 10);
      on_edge += at_faces >= 2 || to_corner < 3;
      ++total;
    }
  }
  EXPECT_GE(static_cast<double>(on_edge), 0.97 * static_cast<double>(total)) << on_edge << " of " << total;
  // The points can be coloured by the estimate's curvature: one float per point, positive along
  // the (convex) edges.
  auto field = c.Get("/api/field?name=curvature");
  ASSERT_TRUE(field);
  ASSERT_EQ(field->status, 200);
  ASSERT_EQ(field->body.size(), 4u * 20000);
  std::vector<float> kappa(20000);
  std::memcpy(kappa.data(), field->body.data(), field->body.size());
  EXPECT_GT(*std::max_element(kappa.begin(), kappa.end()), first["automatic_sigma"].get<double>());
  const json second = run(R"({"sigma_factor": 2})");
  ASSERT_EQ(second["state"], "done");
  EXPECT_NEAR(second["sigma"].get<double>(), 2 * first["automatic_sigma"].get<double>(), 1e-9);
  EXPECT_LT(second["seconds"].get<double>(), first["seconds"].get<double>());  // estimates reused
  // lines.json as the CLI writes it: the library builds the document and its parameters.
  auto lines_json = c.Get("/api/features/lines.json");
  ASSERT_TRUE(lines_json);
  ASSERT_EQ(lines_json->status, 200);
  const json doc = json::parse(lines_json->body);
  EXPECT_EQ(doc["parameters"]["cloud"], "box.ply");
  EXPECT_EQ(doc["parameters"]["neighbours"], 30);
  EXPECT_EQ(doc["parameters"]["junctions"], "continue");
  EXPECT_NEAR(doc["parameters"]["sigma"].get<double>(), second["sigma"].get<double>(), 0);
  EXPECT_EQ(doc["report"]["sigma"], doc["parameters"]["sigma"]);
  auto bad = c.Post("/api/features", R"({"sigma_factor": 1000})", kJsonType.c_str());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  server.stop();
}

TEST_F(Serve, CurvatureColoursWaitForTheFirstFeatureJob) {
  start();
  expect_error(client().Get("/api/field?name=curvature"), 404, "", "run feature extraction first");
}
