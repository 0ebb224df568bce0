// The server's editing members: closed curves, names and hidden flags kept through the design,
// mirrored copies (POST /api/curves/{id}/mirror) on a symmetric surface, and the cloud's units in
// /api/info.
#include "support/serve_fixture.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

using nlohmann::json;
using namespace cloudcurves;
using namespace cloudcurves::test;

namespace {

// z = 20 sin(pi y / 100) over a unit grid on [0, 100]^2: symmetric about the plane y = 50.
Cloud arch_cloud() {
  Cloud c;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) c.points.emplace_back(float(i), float(j), float(20 * std::sin(M_PI * j / 100.0)));
  return c;
}
double arch(double y) { return 20 * std::sin(M_PI * y / 100.0); }

// The distance from p to the polyline `points` (a JSON array of [x, y, z]).
double distance_to(const Vec3d& p, const json& points) {
  double best = 1e300;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const Vec3d a(points[k - 1][0], points[k - 1][1], points[k - 1][2]), b(points[k][0], points[k][1], points[k][2]);
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

class ServeEdit : public Serve {
 protected:
  void start_arch() {
    server::ServerOptions options;
    options.port = 0;
    server_ = std::make_unique<server::Server>(arch_cloud(), "arch.xyz", options);
    server_->start();
    port_ = server_->port();
  }
};

}  // namespace

TEST_F(ServeEdit, ClosedNameAndHiddenAreKeptThroughTheDesign) {
  start();
  auto r = post("/api/curves", R"({"id": "loop", "vertices": [[20, 20, 5], [80, 20, 5], [50, 80, 5]],
                                   "direction": [0, 0, -1], "mode": "explicit", "closed": true,
                                   "name": "Topline – left", "hidden": true})");
  ASSERT_EQ(r->status, 201) << r->body;
  json c = body(r);
  EXPECT_EQ(c["closed"], true);
  EXPECT_EQ(c["name"], "Topline – left");
  EXPECT_EQ(c["hidden"], true);
  // On the plane an explicit closed triangle is its perimeter, back to the first point.
  const double perimeter = 60 + 2 * std::hypot(30.0, 60.0);
  EXPECT_NEAR(c["length"].get<double>(), perimeter, 1e-6);
  EXPECT_EQ(c["points"].front(), c["points"].back());

  // A curve without a name is named by its id; two vertices of a closed curve are incomplete.
  r = post("/api/curves", R"({"id": "two", "vertices": [[20, 20, 5], [80, 20, 5]], "direction": [0, 0, -1], "closed": true})");
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(body(r)["name"], "two");
  EXPECT_EQ(body(r)["hidden"], false);
  EXPECT_EQ(body(r)["status"], "incomplete");

  // The design keeps the members, and loading it back gives the same curves.
  const json design = body(client().Get("/api/design"));
  ASSERT_EQ(design["polylines"].size(), 2u);
  EXPECT_EQ(design["polylines"][0]["closed"], true);
  EXPECT_EQ(design["polylines"][0]["name"], "Topline – left");
  EXPECT_EQ(design["polylines"][0]["hidden"], true);
  const json before = body(client().Get("/api/curves"));
  ASSERT_EQ(put("/api/design", design.dump())->status, 200);
  const json after = body(client().Get("/api/curves"));
  for (const char* key : {"id", "name", "hidden", "closed", "points", "length"})
    EXPECT_EQ(after["curves"][0][key], before["curves"][0][key]) << key;

  // Hidden curves are exported (hiding is a view setting), closed ones closed.
  r = client().Get("/api/export?format=json");
  ASSERT_EQ(r->status, 200);
  const json exported = body(r);
  ASSERT_EQ(exported["curves"].size(), 1u);
  EXPECT_EQ(exported["curves"][0]["closed"], true);
  r = client().Get("/api/export?format=obj");
  EXPECT_NE(r->body.find(" 1\n"), std::string::npos) << r->body;  // the `l` record ends on index 1

  // Names: at most 64 characters (not bytes), no control characters.
  std::string name64;
  for (int i = 0; i < 64; ++i) name64 += "é";
  EXPECT_EQ(put("/api/curves/two", json{{"name", name64}}.dump())->status, 200);
  expect_error(put("/api/curves/two", json{{"name", name64 + "x"}}.dump()), 400, "/name");
  expect_error(put("/api/curves/two", json{{"name", "a\tb"}}.dump()), 400, "/name");
  expect_error(put("/api/curves/two", R"({"hidden": "yes"})"), 400, "/hidden");
  expect_error(put("/api/curves/two", R"({"closed": 1})"), 400, "/closed");
}

TEST_F(ServeEdit, MirrorAcrossTheSymmetryPlaneLiesOnTheCloud) {
  start_arch();
  // Clicked from above at y = 10..40 (one side of the arch's plane of symmetry y = 50).
  auto r = post("/api/curves", R"({"id": "side", "name": "Side", "vertices": [[10, 10, 60], [40, 25, 60], [70, 40, 60]],
                                   "direction": [0, 0, -1], "mode": "smooth-spline", "gamma": 0.3})");
  ASSERT_EQ(r->status, 201) << r->body;
  const json original = body(r);
  ASSERT_EQ(original["status"], "complete");
  r = post("/api/curves/side/mirror", R"({"plane": {"point": [0, 50, 0], "normal": [0, 3, 0]}})");
  ASSERT_EQ(r->status, 201) << r->body;
  const json m = body(r);
  EXPECT_NE(m["id"], "side");
  EXPECT_EQ(m["name"], "Side (mirrored)");
  EXPECT_EQ(m["mode"], "smooth-spline");
  EXPECT_EQ(m["gamma"], 0.3);
  ASSERT_EQ(m["status"], "complete");
  ASSERT_GE(m["points"].size(), 6u);
  for (const auto& p : m["points"]) {
    const Vec3d q(p[0], p[1], p[2]);
    EXPECT_GT(q.y(), 50);                      // the other side
    EXPECT_NEAR(q.z(), arch(q.y()), 0.25);     // on the cloud (its grid is 1 apart)
    const Vec3d back(q.x(), 100 - q.y(), q.z());  // reflected back: on the original curve
    EXPECT_LT(distance_to(back, original["points"]), 1.0);
  }
  EXPECT_NEAR(m["length"].get<double>(), original["length"].get<double>(), 0.02 * original["length"].get<double>());
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 2u);

  expect_error(post("/api/curves/side/mirror", R"({"plane": {"point": [0, 50, 0], "normal": [0, 0, 0]}})"), 400,
               "/plane/normal");
  expect_error(post("/api/curves/side/mirror", R"({"plane": {"point": [0, 50, 0]}})"), 400, "/plane");
  expect_error(post("/api/curves/side/mirror", R"({"plane": {"point": [0, "y", 0], "normal": [0, 1, 0]}})"), 400,
               "/plane/point/1");
  expect_error(post("/api/curves/side/mirror", R"({"plane": {"point": [0, 50, 0], "normal": [0, 1, 0]}, "x": 1})"),
               400, "/x");
  expect_error(post("/api/curves/nope/mirror", R"({"plane": {"point": [0, 50, 0], "normal": [0, 1, 0]}})"), 404);
}

TEST_F(ServeEdit, InfoNamesTheUnits) {
  start();
  EXPECT_EQ(body(client().Get("/api/info"))["units"], "units");
  server_->stop();
  server_.reset();
  server::ServerOptions options;
  options.units = "mm";
  start(options);
  EXPECT_EQ(body(client().Get("/api/info"))["units"], "mm");
}
