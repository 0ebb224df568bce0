// The server's curves are redrawn incrementally (one IncrementalDrawer per curve): after random
// edits in every mode, PUT /api/curves/ID answers exactly what a fresh curve of the same design
// answers, and PUT /api/design keeps each id's drawer with the same guarantee.
#include <cmath>
#include <string>

#include "support/random_cloud.h"
#include "support/serve_fixture.h"

namespace cloudcurves::test {
namespace {

using json = nlohmann::json;

// A wavy surface z = 3 sin(x / 10) cos(y / 13) on a unit grid over [0, 100]^2.
Cloud wavy_cloud() {
  Cloud c;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j)
      c.points.emplace_back(float(i), float(j), static_cast<float>(3 * std::sin(i / 10.0) * std::cos(j / 13.0)));
  return c;
}

struct Design {
  std::vector<Vec3d> vertices, directions;
  json body(const std::string& mode) const {
    json v = json::array(), n = json::array();
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      v.push_back({vertices[i].x(), vertices[i].y(), vertices[i].z()});
      n.push_back({directions[i].x(), directions[i].y(), directions[i].z()});
    }
    return {{"vertices", v}, {"directions", n}, {"mode", mode}};
  }
};

// Move (origin and direction), insert or delete a vertex, as a designer does.
void edit(Design& d, Rng& rng) {
  const std::size_t n = d.vertices.size();
  const double what = rng.uniform();
  if (what < 0.6 || n < 4) {
    const auto i = static_cast<std::size_t>(rng.uniform() * n);
    d.vertices[i] += Vec3d(rng.uniform(-2, 2), rng.uniform(-2, 2), 0);
    d.directions[i] += Vec3d(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0);
  } else if (what < 0.8) {
    const auto i = static_cast<std::size_t>(rng.uniform() * (n - 1));
    d.vertices.insert(d.vertices.begin() + i + 1, 0.5 * (d.vertices[i] + d.vertices[i + 1]) + Vec3d(0, 1.5, 0));
    d.directions.insert(d.directions.begin() + i + 1, d.directions[i]);
  } else {
    const auto i = static_cast<std::size_t>(rng.uniform() * n);
    d.vertices.erase(d.vertices.begin() + i);
    d.directions.erase(d.directions.begin() + i);
  }
}

// What a drawing answer says about the drawing (not its id, its name (by default the id), revision or time).
json drawing_of(json c) {
  for (const char* key : {"id", "name", "revision", "seconds"}) c.erase(key);
  return c;
}

class ServeRedraw : public Serve {
 protected:
  void start_wavy() {
    server::ServerOptions options;
    options.port = 0;
    server_ = std::make_unique<server::Server>(wavy_cloud(), "wavy.xyz", options);
    server_->start();
    port_ = server_->port();
  }
};

TEST_F(ServeRedraw, EditedCurvesAnswerAsFreshOnesInEveryMode) {
  start_wavy();
  for (const std::string mode : {"explicit", "subdivide", "smooth", "spline", "smooth-spline"}) {
    Design d;
    for (int i = 0; i < 8; ++i) {
      d.vertices.emplace_back(10 + 11 * i, 50 + 20 * std::sin(i * 0.8), 20);
      d.directions.emplace_back(0.01 * (i - 4), 0.02, -1);
    }
    json b = d.body(mode);
    b["id"] = "edited";
    ASSERT_EQ(post("/api/curves", b.dump())->status, 201);
    Rng rng(std::hash<std::string>{}(mode));
    for (int round = 0; round < 8; ++round) {
      SCOPED_TRACE(mode + " round " + std::to_string(round));
      edit(d, rng);
      auto r = put("/api/curves/edited", d.body(mode).dump());
      ASSERT_EQ(r->status, 200) << r->body;
      const json edited = body(r);
      r = post("/api/curves", d.body(mode).dump());
      ASSERT_EQ(r->status, 201) << r->body;
      const json fresh = body(r);
      EXPECT_EQ(drawing_of(edited), drawing_of(fresh));
      EXPECT_GE(edited["points"].size(), 2u);
      ASSERT_EQ(client().Delete(("/api/curves/" + fresh["id"].get<std::string>()).c_str())->status, 200);
    }
    ASSERT_EQ(client().Delete("/api/curves/edited")->status, 200);
  }
}

TEST_F(ServeRedraw, LoadingADesignAgainAnswersAsFreshCurves) {
  start_wavy();
  Design d;
  for (int i = 0; i < 6; ++i) {
    d.vertices.emplace_back(15 + 14 * i, 30 + 5 * i, 20);
    d.directions.emplace_back(0, 0, -1);
  }
  json first = d.body("smooth-spline"), second = d.body("explicit");
  first["id"] = "a";
  second["id"] = "b";
  const json design = {{"polylines", {first, second}}};
  auto r = put("/api/design", design.dump());
  ASSERT_EQ(r->status, 200) << r->body;
  const json loaded = body(r);
  // Again, with curve a's second vertex moved: a keeps its drawer, b is unchanged.
  json moved = design;
  moved["polylines"][0]["vertices"][1][1] = 40;
  r = put("/api/design", moved.dump());
  ASSERT_EQ(r->status, 200) << r->body;
  const json again = body(r);
  EXPECT_EQ(drawing_of(again["curves"][1]), drawing_of(loaded["curves"][1]));
  json fresh_a = moved["polylines"][0];
  fresh_a["id"] = "fresh";
  r = post("/api/curves", fresh_a.dump());
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(drawing_of(again["curves"][0]), drawing_of(body(r)));
}

}  // namespace
}  // namespace cloudcurves::test
