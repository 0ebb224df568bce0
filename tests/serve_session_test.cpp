// A working session on `cloudcurves serve`: another cloud opened without a restart (a path, an
// upload), bad files that leave the first cloud in place, the feature job's one progress fraction,
// the latest job's illustration and DXF, and a design preloaded at the start (serve --design).
#include <cloudcurves/core/error.h>

#include "support/serve_fixture.h"
#include "support/temp_dir.h"

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include "feature_progress.h"

using nlohmann::json;
namespace srv = cloudcurves::server;
using namespace cloudcurves::test;

namespace {

// A 30 x 20 grid on the plane z = 5 (600 points): not the fixture's 101 x 101 plane.
std::string small_grid() {
  std::string text;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j) text += std::to_string(i) + " " + std::to_string(j) + " 5\n";
  return text;
}

// Lines the test knows: a ridge, a valley, and one too short to be listed.
struct FixedBackend : srv::FeatureBackend {
  srv::FeatureResult extract(const srv::FeatureParams&, const cloudcurves::ProgressFn& progress,
                             const std::atomic<bool>&) override {
    // What the library's stages report, each from 0 again: the job must not go back.
    for (double f : {0.1, 0.42, 0.05, 0.0, 0.8, 0.3, 1.0}) progress("stage", f);
    const auto line = [](cloudcurves::FeatureType type, std::vector<cloudcurves::Vec3d> points, bool sharp) {
      cloudcurves::FeatureLine l;
      l.type = type;
      l.polyline = std::move(points);
      l.sharp = sharp;
      return l;
    };
    srv::FeatureResult r;
    r.lines.lines.push_back(line(cloudcurves::FeatureType::ridge, {{10, 10, 0}, {30, 20, 0}, {60, 25, 0}}, true));
    r.lines.lines.push_back(line(cloudcurves::FeatureType::ridge, {{5, 5, 0}}, false));
    r.lines.lines.push_back(line(cloudcurves::FeatureType::valley, {{20, 60, 0}, {50, 70, 0}, {80, 60, 0}}, false));
    return r;
  }
};

}  // namespace

class ServeSession : public Serve {
 protected:
  // Polls a job until it is no longer running; `progress` gets every fraction seen.
  json wait_job(const std::string& url, std::vector<double>* progress = nullptr) {
    json j;
    for (int i = 0; i < 2000; ++i) {
      auto r = client().Get(url.c_str());
      if (!r || r->status != 200) return json{{"state", "no answer"}};
      j = json::parse(r->body);
      if (progress) progress->push_back(j["progress"].get<double>());
      if (j["state"] != "running") return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return j;
  }
  json open_path(const std::string& path, std::vector<double>* progress = nullptr) {
    auto r = post("/api/cloud/open", json{{"path", path}}.dump());
    if (!r || r->status != 202) return json{{"state", "refused"}, {"body", r ? r->body : ""}};
    return wait_job(json::parse(r->body)["url"], progress);
  }
  TempDir dir;
};

TEST_F(ServeSession, OpensAnotherCloudByPathAndDropsTheOldCurves) {
  start();
  const json before = body(client().Get("/api/info"));
  ASSERT_EQ(post("/api/curves", R"({"vertices": [[10, 10, 5], [50, 30, 5]], "direction": [0, 0, -1]})")->status, 201);
  const std::string path = dir.write("second.xyz", small_grid());
  std::vector<double> progress;
  const json job = open_path(path, &progress);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["points"], 600);
  EXPECT_EQ(job["progress"], 1.0);
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_GE(progress[i], progress[i - 1]) << i;
  const json after = body(client().Get("/api/info"));
  EXPECT_EQ(after["name"], "second.xyz");
  EXPECT_EQ(after["points"], 600);
  EXPECT_NE(after["cloud_id"], before["cloud_id"]);
  EXPECT_EQ(job["cloud_id"], after["cloud_id"]);
  EXPECT_EQ(after["bbox"]["max"], json({29.0, 19.0, 5.0}));
  EXPECT_EQ(client().Get("/api/points")->body.size(), 12u * 600);
  EXPECT_TRUE(body(client().Get("/api/curves"))["curves"].empty());  // they belonged to the plane
  // A page of the old cloud is told, not served the new one.
  httplib::Headers old_page = {{"X-Cloud-Id", std::to_string(before["cloud_id"].get<int>())}};
  expect_error(client().Get("/api/curves", old_page), 409, "", "another cloud");
  httplib::Headers new_page = {{"X-Cloud-Id", std::to_string(after["cloud_id"].get<int>())}};
  EXPECT_EQ(client().Get("/api/curves", new_page)->status, 200);
  EXPECT_EQ(client().Get("/api/info", old_page)->status, 200);  // how the old page finds out
  // Curves are drawn on the new cloud (z = 5).
  auto r = post("/api/curves", R"({"vertices": [[2, 2, 9], [20, 10, 9]], "direction": [0, 0, -1]})");
  ASSERT_EQ(r->status, 201) << r->body;
  for (const auto& p : body(r)["points"]) EXPECT_NEAR(p[2].get<double>(), 5.0, 1e-6);
}

TEST_F(ServeSession, ABadFileLeavesTheCloudInPlaceWithTheFaultNamed) {
  start();
  const json before = body(client().Get("/api/info"));
  struct Case {
    std::string name, text, words;
  };
  const std::vector<Case> cases = {
      {"garbage.ply", "this is not a ply file\n", "garbage.ply"},
      {"empty.xyz", "", "holds no points"},
      {"nan.xyz", "nan nan nan\nnan 1 2\n", "NaN"},
  };
  for (const Case& c : cases) {
    const json job = open_path(dir.write(c.name, c.text));
    EXPECT_EQ(job["state"], "failed") << c.name << ": " << job.dump();
    const std::string error = job.value("error", "");
    EXPECT_NE(error.find(c.name), std::string::npos) << error;
    EXPECT_NE(error.find(c.words), std::string::npos) << error;
    EXPECT_EQ(body(client().Get("/api/info"))["cloud_id"], before["cloud_id"]) << c.name;
  }
  expect_error(post("/api/cloud/open", json{{"path", dir.path("missing.ply")}}.dump()), 404, "/path", "missing.ply");
  expect_error(post("/api/cloud/open", json{{"path", dir.write("notes.doc", "x")}}.dump()), 400, "/path", "notes.doc");
  expect_error(post("/api/cloud/open", R"({"path": ""})"), 400, "/path");
  expect_error(post("/api/cloud/open", R"({"file": "a.ply"})"), 400, "/file");
  expect_error(client().Get("/api/cloud/jobs/99"), 404);
  EXPECT_EQ(body(client().Get("/api/info"))["points"], 101 * 101);
}

TEST_F(ServeSession, UploadsAreStreamedToAFileWithinTheLimit) {
  srv::ServerOptions o;
  o.max_upload_bytes = 20000;
  start(o);
  EXPECT_EQ(body(client().Get("/api/info"))["limits"]["max_upload_bytes"], 20000);
  const std::string grid = small_grid();
  ASSERT_LT(grid.size(), 20000u);
  auto r = client().Post("/api/cloud/upload?name=grid%20(2).xyz", grid, "application/octet-stream");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(body(r)["bytes"], grid.size());
  const json job = wait_job(body(r)["url"]);
  ASSERT_EQ(job["state"], "done") << job.dump();
  const json info = body(client().Get("/api/info"));
  EXPECT_EQ(info["name"], "grid (2).xyz");
  EXPECT_EQ(info["points"], 600);
  // Over the limit: 413 (announced or not), and the cloud stays.
  std::string big = grid;
  while (big.size() <= 20000) big += grid;
  expect_error(client().Post("/api/cloud/upload?name=big.xyz", big, "application/octet-stream"), 413, "", "upload limit");
  // The name gives the format; the body is the file.
  expect_error(client().Post("/api/cloud/upload?name=grid.docx", grid, "application/octet-stream"), 400, "", "grid.docx");
  expect_error(client().Post("/api/cloud/upload?name=../x.xyz", grid, "application/octet-stream"), 400, "", "name");
  expect_error(client().Post("/api/cloud/upload", grid, "application/octet-stream"), 400, "", "name");
  expect_error(client().Post("/api/cloud/upload?name=g.xyz", grid, "application/json"), 415);
  // A wrong format in the bytes fails the job, naming the upload's name (not the temporary file).
  r = client().Post("/api/cloud/upload?name=broken.ply", std::string("ply\nformat binary_little_endian 1.0\nelement vertex 5\nend_header\n"),
                    "application/octet-stream");
  ASSERT_EQ(r->status, 202) << r->body;
  const json failed = wait_job(body(r)["url"]);
  EXPECT_EQ(failed["state"], "failed");
  const std::string error = failed.value("error", "");
  EXPECT_EQ(error.rfind("broken.ply", 0), 0u) << error;
  EXPECT_EQ(error.find("cloudcurves-upload"), std::string::npos) << error;
  EXPECT_EQ(body(client().Get("/api/info"))["name"], "grid (2).xyz");
  // JSON bodies keep their own limit.
  expect_error(post("/api/curves", std::string(o.max_body_bytes + 10, ' ')), 413);
}

TEST_F(ServeSession, OpeningResetsTheFeatureJobs) {
  srv::ServerOptions o;
  int backends = 0;
  o.features = [&backends](const cloudcurves::Cloud&, const cloudcurves::KdTree&) {
    ++backends;
    return std::make_unique<FixedBackend>();
  };
  start(o);
  auto r = post("/api/features", "{}");
  ASSERT_EQ(r->status, 202);
  std::vector<double> progress;
  const json done = wait_job(body(r)["url"], &progress);
  ASSERT_EQ(done["state"], "done");
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_GE(progress[i], progress[i - 1]) << i;
  EXPECT_TRUE(body(client().Get("/api/features")).contains("latest"));
  ASSERT_EQ(open_path(dir.write("second.xyz", small_grid()))["state"], "done");
  EXPECT_EQ(backends, 2);  // the new cloud's own estimates
  EXPECT_FALSE(body(client().Get("/api/features")).contains("latest"));
  expect_error(client().Get("/api/features/lines.json"), 409);
}

TEST(ServeProgress, StagesMapOntoOneFractionThatNeverDecreases) {
  srv::StageProgress p({{"a", 1}, {"b", 3}, {"c", 1}}, 0.2, 0.7);
  EXPECT_DOUBLE_EQ(p.value(), 0.2);
  EXPECT_DOUBLE_EQ(p("a", 0.5), 0.2 + 0.5 * 0.1);
  EXPECT_DOUBLE_EQ(p("a", 1), 0.3);
  EXPECT_DOUBLE_EQ(p("b", 0), 0.3);  // the next stage starts where the last ended
  EXPECT_DOUBLE_EQ(p("b", 0.5), 0.3 + 0.5 * 0.3);
  EXPECT_DOUBLE_EQ(p("a", 0.1), 0.45);  // a stage met again holds the bar
  EXPECT_DOUBLE_EQ(p("unknown", 1), 0.45);
  EXPECT_DOUBLE_EQ(p("b", 0.2), 0.45);  // a stage going back, too
  EXPECT_DOUBLE_EQ(p("c", 1), 0.7);
  // The library's stages, in its order, give 0..1 over the two parts.
  srv::StageProgress e = srv::estimate_progress(), l = srv::lines_progress(srv::kEstimatesShare);
  EXPECT_DOUBLE_EQ(e.value(), 0);
  double last = 0;
  for (const char* stage :
       {"preparing", "neighbours", "normals", "sheets", "selection", "renormals", "orientation", "curvature"}) {
    EXPECT_GT(e(stage, 1), last) << stage;
    last = e.value();
  }
  EXPECT_DOUBLE_EQ(last, l.value());
  for (const char* stage : {"strength", "growing", "cleaning", "closing", "smoothing"}) {
    EXPECT_GT(l(stage, 1), last) << stage;
    last = l.value();
  }
  EXPECT_DOUBLE_EQ(last, 1);
  srv::StageProgress later = srv::estimate_progress(false);  // no preparation after the first job
  EXPECT_GT(later("neighbours", 0.5), 0);
  EXPECT_LT(later.value(), e.value());
  EXPECT_DOUBLE_EQ(later("curvature", 1), srv::kEstimatesShare);
  EXPECT_DOUBLE_EQ(srv::lines_progress(0).value(), 0);  // estimates reused: the lines are the whole job
}

TEST_F(ServeSession, TheLatestJobAsIllustrationAndDxf) {
  srv::ServerOptions o;
  o.features = [](const cloudcurves::Cloud&, const cloudcurves::KdTree&) { return std::make_unique<FixedBackend>(); };
  start(o);
  expect_error(client().Get("/api/features/illustration.svg"), 409, "", "no finished feature job");
  expect_error(client().Get("/api/features/lines.dxf"), 409);
  const json job = wait_job(body(post("/api/features", "{}"))["url"]);
  ASSERT_EQ(job["state"], "done");
  ASSERT_EQ(job["lines"].size(), 2u);

  auto r = client().Get("/api/features/illustration.svg?views=front,back&style=lithic");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_EQ(r->get_header_value("X-Feature-Lines"), "2");
  const std::string& svg = r->body;
  EXPECT_NE(svg.find("<g id=\"front\""), std::string::npos);
  EXPECT_NE(svg.find("<g id=\"back\""), std::string::npos);
  EXPECT_NE(svg.find("<g id=\"scale-bar\""), std::string::npos);
  EXPECT_EQ(svg.find("<g id=\"left\""), std::string::npos);
  // Every path VIEW-lineK is the job's lines[K]: the ridge is sharp (thick), the valley thin.
  std::set<int> drawn;
  const std::regex path_id("id=\"(front|back)-line([0-9]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path_id); it != std::sregex_iterator(); ++it)
    drawn.insert(std::stoi((*it)[2]));
  EXPECT_EQ(drawn, (std::set<int>{0, 1})) << "lines drawn";
  EXPECT_NE(svg.find("class=\"ridges sharp\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"valleys\""), std::string::npos);
  r = client().Get("/api/features/illustration.svg?views=left&style=analysis");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_NE(r->body.find("<g id=\"left\""), std::string::npos);
  EXPECT_NE(r->body.find("id=\"shading\""), std::string::npos);
  expect_error(client().Get("/api/features/illustration.svg?views=front,top"), 400, "", "\"top\"");
  expect_error(client().Get("/api/features/illustration.svg?views=front,front"), 400, "", "twice");
  expect_error(client().Get("/api/features/illustration.svg?style=pretty"), 400, "", "style=\"pretty\"");
  expect_error(client().Get("/api/features/illustration.svg?scale=-1"), 400, "", "scale");

  r = client().Get("/api/features/lines.dxf");
  ASSERT_EQ(r->status, 200);
  // R12 DXF: group code / value line pairs; one POLYLINE per listed line, on its layer, with its
  // vertices, ending in EOF.
  std::vector<std::string> rows;
  std::istringstream in(r->body);
  for (std::string line; std::getline(in, line);) rows.push_back(line.substr(0, line.find_last_not_of("\r ") + 1));
  ASSERT_EQ(rows.size() % 2, 0u);
  std::vector<std::string> layers;
  int vertices = 0;
  for (std::size_t i = 0; i + 1 < rows.size(); i += 2) {
    const std::string code = rows[i].substr(rows[i].find_first_not_of(' '));
    if (code == "0" && rows[i + 1] == "POLYLINE") layers.emplace_back();
    if (code == "0" && rows[i + 1] == "VERTEX") ++vertices;
    if (code == "8" && !layers.empty() && layers.back().empty()) layers.back() = rows[i + 1];
  }
  EXPECT_EQ(rows.back(), "EOF");
  EXPECT_EQ(layers, (std::vector<std::string>{"RIDGES_SHARP", "VALLEYS"}));
  EXPECT_EQ(vertices, 6);
}

TEST_F(ServeSession, ADesignIsLoadedBeforeListening) {
  srv::ServerOptions o;
  o.port = 0;
  server_ = std::make_unique<srv::Server>(plane_cloud(), "plane.xyz", o);
  EXPECT_EQ(server_->load_design(R"({"polylines": [{"id": "topline", "vertices": [[10, 10, 5], [50, 30, 5]],
                                                     "direction": [0, 0, -1]}]})",
                                 "design.json"),
            1u);
  try {
    server_->load_design(R"({"polylines": [{"vertices": [[1, 2]], "direction": [0, 0, -1]}]})", "bad.json");
    ADD_FAILURE() << "a bad design was loaded";
  } catch (const cloudcurves::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: /polylines/0/vertices/0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(server_->load_design("{not json", "broken.json"), cloudcurves::Error);
  server_->start();
  port_ = server_->port();
  const json curves = body(client().Get("/api/curves"));
  ASSERT_EQ(curves["curves"].size(), 1u);  // the good design, untouched by the bad ones
  EXPECT_EQ(curves["curves"][0]["id"], "topline");
  EXPECT_EQ(curves["curves"][0]["status"], "complete");
}

namespace {

// Runs until cancelled (at most 30 s).
struct UntilCancelled : srv::FeatureBackend {
  srv::FeatureResult extract(const srv::FeatureParams&, const cloudcurves::ProgressFn& progress,
                             const std::atomic<bool>& cancelled) override {
    progress("stage", 0.5);
    for (int i = 0; i < 3000 && !cancelled; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return {};
  }
};

}  // namespace

TEST_F(ServeSession, RequestsDuringAnOpenFinishOnTheCloudTheyStartedWith) {
  srv::ServerOptions o;
  o.features = [](const cloudcurves::Cloud&, const cloudcurves::KdTree&) { return std::make_unique<UntilCancelled>(); };
  start(o);
  // A job runs on the first cloud when it goes: it is cancelled with it, nothing waits for 30 s.
  ASSERT_EQ(post("/api/features", "{}")->status, 202);
  const std::string path = dir.write("second.xyz", small_grid());
  std::atomic<bool> done{false};
  std::atomic<int> answers{0}, wrong{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 4; ++t)
    readers.emplace_back([&] {
      httplib::Client c = client();
      while (!done) {
        auto r = c.Get("/api/points");
        if (!r || r->status != 200) {
          ++wrong;
          continue;
        }
        // Each answer is one whole cloud: the first (id 1, the plane) or an opened grid.
        const bool plane = r->get_header_value("X-Cloud-Id") == "1";
        wrong += r->body.size() != 12u * (plane ? 101 * 101 : 600);
        ++answers;
      }
    });
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 3; ++k) EXPECT_EQ(open_path(path)["state"], "done") << k;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(answers, 0);
  EXPECT_LT(seconds, 25) << "an open waited for the old cloud's feature job";  // "does not hang", not a timing
  EXPECT_EQ(body(client().Get("/api/info"))["cloud_id"], 4);
}
