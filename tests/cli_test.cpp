// The command-line program end to end: exit codes, output, no partial files.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/io/polyline_io.h>
#include <gtest/gtest.h>

#include "support/analytic.h"
#include "support/cli_run.h"
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

using cloudcurves::test::CliRun;
using cloudcurves::test::run_cli;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cloudcurves_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write_text(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
  std::size_t files_in_dir() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {})); }
  fs::path dir_;
};

}  // namespace

TEST_F(Cli, HelpExitsZeroForEveryCommand) {
  for (const char* cmd : {"--help", "info --help", "convert --help", "sample --help", "serve --help"}) {
    const CliRun r = run_cli(cmd);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
  }
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli("serve " + path("missing.ply") + " --port 0").code, 2);  // fails before it listens
  EXPECT_EQ(run_cli("serve --port 70000 x.ply").code, 2);
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("frobnicate").code, 2);
  EXPECT_EQ(run_cli("info").code, 2);
  EXPECT_EQ(run_cli("info a.ply --threads -3").code, 2);
}

TEST_F(Cli, InfoReportsPlainPointCountAndJson) {
  write_text("c.xyz", "0 0 0\n1 0 0\n0 2 0\n0 0 3\n");
  const CliRun r = run_cli("info " + path("c.xyz"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("points: 4\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bbox max: 1 2 3"), std::string::npos) << r.out;
  const CliRun j = run_cli("info --json " + path("c.xyz"));
  ASSERT_EQ(j.code, 0) << j.out;
  const auto json = nlohmann::json::parse(j.out);
  EXPECT_EQ(json["points"], 4);
  EXPECT_EQ(json["extent"][2], 3.0);
  // Nearest-neighbour distances: 1, 1, 2, 3 -> mean 1.75.
  EXPECT_DOUBLE_EQ(json["spacing"].get<double>(), 1.75);
}

TEST_F(Cli, BadInputExitsTwoWithMessageNamingTheFile) {
  CliRun r = run_cli("info " + path("missing.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("missing.ply"), std::string::npos) << r.out;
  write_text("bad.xyz", "0 0 0\n1 zz 0\n");
  r = run_cli("info " + path("bad.xyz"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad.xyz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 2"), std::string::npos) << r.out;
  r = run_cli("info " + path("cloud.las"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown"), std::string::npos) << r.out;
}

TEST_F(Cli, ConvertRoundTripsAndRestoresSourceOrder) {
  write_text("c.xyz", "x y z intensity\n5 5 5 1\n0 0 0 2\n9 1 3 3\n1 1 1 4\n");
  ASSERT_EQ(run_cli("convert " + path("c.xyz") + " " + path("c.ply")).code, 0);
  ASSERT_EQ(run_cli("convert " + path("c.ply") + " " + path("back.csv")).code, 0);
  const auto back = cloudcurves::read_cloud(path("back.csv"));
  ASSERT_EQ(back.cloud.size(), 4u);
  EXPECT_EQ(back.cloud.points[0], cloudcurves::Vec3f(5, 5, 5));
  EXPECT_EQ(back.cloud.points[2], cloudcurves::Vec3f(9, 1, 3));
  ASSERT_NE(back.cloud.field("intensity"), nullptr);
  EXPECT_EQ(back.cloud.field("intensity")->values[3], 4.f);
}

TEST_F(Cli, FailedConvertLeavesNoOutput) {
  write_text("bad.xyz", "0 0 0\n1 1\n");
  const std::size_t before = files_in_dir();
  EXPECT_EQ(run_cli("convert " + path("bad.xyz") + " " + path("out.ply")).code, 2);
  EXPECT_FALSE(fs::exists(path("out.ply")));
  EXPECT_EQ(files_in_dir(), before);
  EXPECT_EQ(run_cli("convert " + path("bad.xyz") + " " + path("out.las")).code, 2);
}

TEST_F(Cli, NanPointsAreDroppedWithOneWarningOrRefusedUnderStrict) {
  write_text("n.xyz", "0 0 0\nnan 0 0\n1 1 1\n2 2 inf\n");
  CliRun r = run_cli("info " + path("n.xyz"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("points: 2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dropped 2"), std::string::npos) << r.out;
  r = run_cli("info --strict " + path("n.xyz"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("line 2"), std::string::npos) << r.out;
}

TEST_F(Cli, SampleWritesTheRequestedNumberOfPoints) {
  for (const char* shape : {"patch", "last", "stone"}) {
    const std::string out = path(std::string(shape) + ".ply");
    const CliRun r = run_cli(std::string("sample ") + shape + " -n 5000 -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(cloudcurves::read_cloud(out).cloud.size(), 5000u) << shape;
  }
  EXPECT_EQ(run_cli("sample cube -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample patch -n 0 -o " + path("x.ply")).code, 2);
}

TEST_F(Cli, SampleStoneFamiliesAndTheirExactRidges) {
  // The default family is the handaxe, byte for byte.
  ASSERT_EQ(run_cli("-q sample stone -n 3000 --seed 4 -o " + path("default.xyz")).code, 0);
  ASSERT_EQ(run_cli("-q sample stone --family handaxe -n 3000 --seed 4 -o " + path("handaxe.xyz")).code, 0);
  auto text = [&](const std::string& name) {
    std::ifstream in(path(name));
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text("default.xyz"), text("handaxe.xyz"));
  const CliRun r = run_cli("sample stone --family biface -n 5000 --noise 0.05 --noise-model gaussian --ridges " +
                           path("ridges.obj") + " -o " + path("biface.ply"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("(stone biface)"), std::string::npos) << r.out;
  const cloudcurves::Cloud biface = cloudcurves::read_cloud(path("biface.ply")).cloud;
  EXPECT_EQ(biface.size(), 5000u);
  double zmax = 0;
  for (const auto& p : biface.points) zmax = std::max(zmax, static_cast<double>(std::abs(p.z())));
  EXPECT_LT(zmax, 7.5);  // thin: the handaxe reaches 12.5
  EXPECT_GT(cloudcurves::read_polylines(path("ridges.obj")).size(), 200u);
  // --family and --ridges belong to SHAPE stone; unknown families and noise models are refused.
  EXPECT_EQ(run_cli("sample patch --family biface -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample patch --family handaxe -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample last --ridges " + path("r.obj") + " -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample stone --family blade -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample stone --noise-model laplace -o " + path("x.ply")).code, 2);
}

TEST_F(Cli, SampleLastSidesMeasurementsAndItsStyleLinesAsADesign) {
  // --side left is the mirror image in y; --heel-height raises the heel seat.
  ASSERT_EQ(run_cli("-q sample last -n 20000 -o " + path("right.ply")).code, 0);
  ASSERT_EQ(run_cli("-q sample last --side left -n 20000 -o " + path("left.ply")).code, 0);
  const auto right = cloudcurves::bounding_box(cloudcurves::read_cloud(path("right.ply")).cloud);
  const auto left = cloudcurves::bounding_box(cloudcurves::read_cloud(path("left.ply")).cloud);
  EXPECT_NEAR(left.min.y(), -right.max.y(), 0.3);
  EXPECT_NEAR(left.max.y(), -right.min.y(), 0.3);
  EXPECT_NEAR(left.min.z(), right.min.z(), 0.05);
  EXPECT_NEAR(right.extent().x(), 270, 0.5);
  ASSERT_EQ(run_cli("-q sample last --length 300 --ball-width 110 -n 20000 -o " + path("big.ply")).code, 0);
  const auto big = cloudcurves::bounding_box(cloudcurves::read_cloud(path("big.ply")).cloud);
  EXPECT_NEAR(big.extent().x(), 300, 0.5);
  EXPECT_NEAR(big.extent().y(), 110, 4);
  // --design writes the five style lines, and `draw` draws each of them onto the cloud.
  CliRun r = run_cli("sample last -n 20000 --design " + path("style.json") + " -o " + path("last.ply"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote 5 style lines"), std::string::npos) << r.out;
  r = run_cli("draw " + path("last.ply") + " --design " + path("style.json") + " -o " + path("curves.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("drew 5 curve(s)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("missed"), std::string::npos) << r.out;
  std::ifstream in(path("curves.json"));
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* id : {"topline", "vamp", "quarter_lateral", "quarter_medial", "featherline"})
    EXPECT_NE(text.find(std::string("\"") + id + "\""), std::string::npos) << id;
  // Options of SHAPE last elsewhere, impossible measurements and a design that is not JSON are refused.
  EXPECT_EQ(run_cli("sample patch --side left -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample stone --design " + path("d.json") + " -o " + path("x.ply")).code, 2);
  r = run_cli("sample last --heel-height 60 -o " + path("x.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("heel_height"), std::string::npos) << r.out;
  EXPECT_EQ(run_cli("sample last --design " + path("d.txt") + " -o " + path("x.ply")).code, 2);
  EXPECT_EQ(run_cli("sample last --side middle -o " + path("x.ply")).code, 2);
  r = run_cli("sample last --length 120 -o " + path("x.ply"));  // 100 mm wide: not a last's proportions
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("ball_width"), std::string::npos) << r.out;
}

namespace {
// A 41 x 41 grid on the plane z = 2, spacing 0.5.
std::string plane_grid() {
  std::string text;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) text += std::to_string(i * 0.5) + " " + std::to_string(j * 0.5) + " 2\n";
  return text;
}
}  // namespace

TEST_F(Cli, ProjectKeepsRayOrderAndReportsMisses) {
  write_text("plane.xyz", plane_grid());
  write_text("rays.json", R"({"rays": [{"p": [5.2, 7.3, 10], "n": [0, 0, -3]},
                                       {"p": [5, 5, 10], "n": [1, 0, 0]},
                                       {"p": [12.1, 3.4, -4], "n": [0.1, 0, 1]}]})");
  const CliRun r = run_cli("project " + path("plane.xyz") + " --rays " + path("rays.json") + " -o " + path("out.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(path("out.json"));
  const auto json = nlohmann::json::parse(in);
  ASSERT_EQ(json["points"].size(), 3u);
  const auto& hit = json["points"][0];
  EXPECT_EQ(hit["status"], "converged");
  EXPECT_NEAR(hit["p"][0].get<double>(), 5.2, 1e-3);
  EXPECT_NEAR(hit["p"][1].get<double>(), 7.3, 1e-3);
  EXPECT_NEAR(hit["p"][2].get<double>(), 2.0, 0.025);
  EXPECT_EQ(json["points"][1]["status"], "miss");  // parallel to the plane, 8 above it
  EXPECT_TRUE(json["points"][1]["p"].is_null());
  // The exact hit of ray 2 is (12.1 + 0.6, 3.4, 2).
  EXPECT_NEAR(json["points"][2]["p"][0].get<double>(), 12.7, 0.01);
  EXPECT_NEAR(json["points"][2]["p"][2].get<double>(), 2.0, 0.025);
}

TEST_F(Cli, ProjectRefusesBadRequestsWithTheJsonPath) {
  write_text("plane.xyz", plane_grid());
  write_text("zero.json", R"({"rays": [{"p": [1, 1, 5], "n": [0, 0, -1]}, {"p": [1, 1, 5], "n": [0, 0, 0]}]})");
  CliRun r = run_cli("project " + path("plane.xyz") + " --rays " + path("zero.json") + " -o " + path("out.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/rays/1/n"), std::string::npos) << r.out;
  write_text("nan.json", R"({"rays": [{"p": [1, "x", 5], "n": [0, 0, -1]}]})");
  r = run_cli("project " + path("plane.xyz") + " --rays " + path("nan.json") + " -o " + path("out.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/rays/0/p/1"), std::string::npos) << r.out;
  write_text("broken.json", R"({"rays": [)");
  r = run_cli("project " + path("plane.xyz") + " --rays " + path("broken.json") + " -o " + path("out.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("invalid JSON"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("out.json")));
}

TEST_F(Cli, DrawWritesOnePolylinePerDesignCurveOnTheCloud) {
  write_text("plane.xyz", plane_grid());
  write_text("design.json", R"({"polylines": [
      {"id": "a", "vertices": [[2, 2, 9], [10, 6, 9], [18, 3, 9]], "direction": [0, 0, -1]},
      {"id": "b", "vertices": [[3, 15, 6], [15, 16, 6]], "directions": [[0, 0, -1], [0, 0, -1]]}]})");
  for (const char* mode : {"explicit", "subdivide", "smooth", "spline", "smooth-spline"}) {
    const CliRun r = run_cli("draw " + path("plane.xyz") + " --design " + path("design.json") + " --mode " + mode +
                             " -o " + path("curves.obj"));
    ASSERT_EQ(r.code, 0) << mode << "\n" << r.out;
    std::ifstream in(path("curves.obj"));
    std::string line;
    int l_records = 0, v_records = 0;
    while (std::getline(in, line)) {
      if (line.rfind("l ", 0) == 0) ++l_records;
      if (line.rfind("v ", 0) == 0) {
        ++v_records;
        double x, y, z;
        ASSERT_EQ(std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z), 3);
        EXPECT_NEAR(z, 2.0, 0.05) << mode << ": " << line;  // on the plane
      }
    }
    EXPECT_EQ(l_records, 2) << mode;
    EXPECT_GE(v_records, 5) << mode;
  }
  ASSERT_EQ(run_cli("draw " + path("plane.xyz") + " --design " + path("design.json") + " -o " + path("c.json")).code, 0);
  std::ifstream in(path("c.json"));
  const auto json = nlohmann::json::parse(in);
  ASSERT_EQ(json["curves"].size(), 2u);
  EXPECT_EQ(json["curves"][0]["id"], "a");
  EXPECT_EQ(json["curves"][1]["id"], "b");
  EXPECT_TRUE(json["curves"][0].contains("spline"));
}

TEST_F(Cli, DrawRefusesBadDesignsAndParameters) {
  write_text("plane.xyz", plane_grid());
  write_text("one.json", R"({"polylines": [{"vertices": [[2, 2, 9]], "direction": [0, 0, -1]}]})");
  CliRun r = run_cli("draw " + path("plane.xyz") + " --design " + path("one.json") + " -o " + path("c.obj"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/polylines/0/vertices"), std::string::npos) << r.out;
  write_text("ok.json", R"({"polylines": [{"vertices": [[2, 2, 9], [8, 2, 9]], "direction": [0, 0, -1]}]})");
  r = run_cli("draw " + path("plane.xyz") + " --design " + path("ok.json") + " --gamma 1.5 -o " + path("c.obj"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("gamma"), std::string::npos) << r.out;
  r = run_cli("draw " + path("plane.xyz") + " --design " + path("ok.json") + " -o " + path("c.txt"));
  EXPECT_EQ(r.code, 2);
  write_text("rep.json", R"({"polylines": [{"vertices": [[2, 2, 9], [2, 2, 9], [5, 5, 9]], "direction": [0, 0, -1]}]})");
  r = run_cli("draw " + path("plane.xyz") + " --design " + path("rep.json") + " -o " + path("c.obj"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(path("c.obj")));
}

TEST_F(Cli, ProjectAndDrawOnEmptyOnePointAndFarClouds) {
  write_text("empty.xyz", "");
  write_text("one.xyz", "1 2 3\n");
  write_text("plane.xyz", plane_grid());
  write_text("rays.json", R"({"rays": [{"p": [1, 2, 10], "n": [0, 0, -1]}, {"p": [5, 5, 10], "n": [0, 0, -1]}]})");
  write_text("design.json", R"({"polylines": [{"vertices": [[1, 2, 9], [2, 2, 9]], "direction": [0, 0, -1]}]})");
  write_text("far.json", R"({"polylines": [{"vertices": [[100, 100, 9], [110, 100, 9]], "direction": [0, 0, -1]}]})");
  // An empty cloud is refused by name.
  CliRun r = run_cli("project " + path("empty.xyz") + " --rays " + path("rays.json") + " -o " + path("o.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no points"), std::string::npos) << r.out;
  // One point: a ray through it lands on it, the other misses (method.md A.3 on a one-point cloud).
  r = run_cli("project " + path("one.xyz") + " --rays " + path("rays.json") + " -o " + path("o.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(path("o.json"));
  const auto json = nlohmann::json::parse(in);
  EXPECT_EQ(json["points"][0]["status"], "converged");
  EXPECT_NEAR(json["points"][0]["p"][2].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(json["points"][1]["status"], "miss");
  // Drawing needs a spacing: a one-point cloud is a clear error, not a parameter complaint.
  r = run_cli("draw " + path("one.xyz") + " --design " + path("design.json") + " -o " + path("c.obj"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no point spacing"), std::string::npos) << r.out;
  // A design nowhere near the cloud: the curve misses, named by its JSON path; nothing written.
  r = run_cli("draw " + path("plane.xyz") + " --design " + path("far.json") + " -o " + path("c.obj"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/polylines/0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("misses the cloud"), std::string::npos) << r.out;
  // JSON has no NaN: a NaN token is invalid JSON, with its byte offset.
  write_text("nan.json", R"({"rays": [{"p": [1, 2, NaN], "n": [0, 0, -1]}]})");
  r = run_cli("project " + path("plane.xyz") + " --rays " + path("nan.json") + " -o " + path("o2.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("invalid JSON"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("c.obj")));
  EXPECT_FALSE(fs::exists(path("o2.json")));
}

TEST_F(Cli, FeaturesWritesTheLinesTheDrawingAndTheParameters) {
  ASSERT_EQ(run_cli("-q sample stone -n 30000 -o " + path("stone.ply")).code, 0);
  const CliRun r = run_cli("features " + path("stone.ply") + " -o " + path("out") + " --dxf");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ridge"), std::string::npos) << r.out;
  for (const char* f : {"ridges.obj", "valleys.obj", "lines.json", "illustration.svg", "lines.dxf"})
    EXPECT_TRUE(fs::exists(fs::path(path("out")) / f)) << f;
  std::ifstream in(fs::path(path("out")) / "lines.json");
  const auto json = nlohmann::json::parse(in);
  ASSERT_TRUE(json.contains("parameters"));
  EXPECT_TRUE(json["parameters"]["sigma_automatic"].get<bool>());
  EXPECT_EQ(json["parameters"]["axes"], "local");
  std::size_t ridges = 0;
  for (const auto& line : json["lines"]) {
    ASSERT_TRUE(line["type"] == "ridge" || line["type"] == "valley");
    EXPECT_GE(line["points"].size(), 2u);
    EXPECT_TRUE(line.contains("sharp"));
    // Cubic, or lower for lines too short for four control points.
    const std::size_t controls = line["spline"]["control_points"].size();
    EXPECT_EQ(line["spline"]["degree"].get<std::size_t>(), std::min<std::size_t>(3, controls - 1));
    ridges += line["type"] == "ridge";
  }
  EXPECT_GT(ridges, 10u);
  // One OBJ `l` record per ridge line.
  std::ifstream obj(fs::path(path("out")) / "ridges.obj");
  std::string text;
  std::size_t l_records = 0;
  while (std::getline(obj, text)) l_records += text.rfind("l ", 0) == 0;
  EXPECT_EQ(l_records, ridges);
  // The source indices refer to the file's order: the first line's first point is a file point.
  const auto first = json["lines"][0]["source_points"][0].get<std::size_t>();
  EXPECT_LT(first, 30000u);
}

TEST_F(Cli, FeaturesRefusesBadInputAndLeavesNothing) {
  write_text("few.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0.5 0.5 0.1\n");
  CliRun r = run_cli("features " + path("few.xyz") + " -o " + path("out"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("neighbours"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("out") + "/lines.json"));
  ASSERT_EQ(run_cli("-q sample stone -n 5000 -o " + path("stone.ply")).code, 0);
  r = run_cli("features " + path("stone.ply") + " -o " + path("o2") + " --views front,top");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("top"), std::string::npos) << r.out;
  r = run_cli("features " + path("stone.ply") + " -o " + path("o3") + " --axes xq");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("axes"), std::string::npos) << r.out;
  write_text("file", "x");
  r = run_cli("features " + path("stone.ply") + " -o " + path("file"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not a folder"), std::string::npos) << r.out;
}

namespace {

// Mean distance of a features run's line points to the nearest edge of the box |x| <= h.x, ...
// (the exact creases), over the points within `cap` of an edge.
double mean_distance_to_box_edges(const nlohmann::json& lines, const cloudcurves::Vec3d& h, double cap) {
  double sum = 0;
  std::size_t n = 0;
  for (const auto& line : lines["lines"])
    for (const auto& q : line["points"]) {
      const cloudcurves::Vec3d p(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
      const double best = cloudcurves::sample::box_edge_distance(p, h);
      if (best <= cap) {
        sum += best;
        ++n;
      }
    }
  return n ? sum / static_cast<double>(n) : INFINITY;
}

}  // namespace

TEST_F(Cli, FeaturesStagesBeyondThePaperCanEachBeSwitchedOff) {
  cloudcurves::sample::SampleOptions o;
  o.points = 40000;
  o.seed = 3;
  const cloudcurves::Vec3d size(40, 30, 20);
  cloudcurves::write_cloud(path("box.ply"), cloudcurves::sample::sample_box(size, o));
  CliRun r = run_cli("-q features " + path("box.ply") + " -o " + path("all") + " --no-svg");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run_cli("-q features " + path("box.ply") + " -o " + path("none") +
              " --no-svg --no-place --no-trim --no-split-lands --keep-copies --all-sheets");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto read = [&](const char* dir) { return nlohmann::json::parse(std::ifstream(fs::path(path(dir)) / "lines.json")); };
  const nlohmann::json all = read("all"), none = read("none");
  for (const char* key : {"place_on_crease", "trim_off_crease", "split_lands"}) {
    EXPECT_TRUE(all["parameters"][key].get<bool>()) << key;
    EXPECT_FALSE(none["parameters"][key].get<bool>()) << key;
  }
  EXPECT_TRUE(all["parameters"]["own_sheet"].get<bool>());
  EXPECT_FALSE(none["parameters"]["own_sheet"].get<bool>());
  EXPECT_EQ(none["parameters"]["sheet_cuts"].get<int>(), 0);
  EXPECT_GT(all["parameters"]["duplicate_spacings"].get<double>(), 0);
  EXPECT_EQ(none["parameters"]["duplicate_spacings"].get<double>(), 0);
  EXPECT_EQ(none["report"]["duplicate_lines"].get<int>(), 0);
  // The fold test needs the placement's turns: off with it, and on its own with --keep-flat.
  EXPECT_GT(all["parameters"]["face_turn_sigmas"].get<double>(), 0);
  EXPECT_EQ(none["parameters"]["face_turn_sigmas"].get<double>(), 0);
  r = run_cli("-q features " + path("box.ply") + " -o " + path("flat") + " --no-svg --keep-flat");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json flat = read("flat");
  EXPECT_EQ(flat["parameters"]["face_turn_sigmas"].get<double>(), 0);
  EXPECT_TRUE(flat["parameters"]["place_on_crease"].get<bool>());
  EXPECT_EQ(flat["report"]["flat_lines"].get<int>(), 0);
  EXPECT_FALSE(flat["report"].contains("face_turn"));
  EXPECT_TRUE(all["report"].contains("face_turn"));
  // The open-border test: on by default, off with --keep-borders.
  EXPECT_TRUE(all["parameters"]["drop_open_borders"].get<bool>());
  r = run_cli("-q features " + path("box.ply") + " -o " + path("borders") + " --no-svg --keep-borders");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json borders = read("borders");
  EXPECT_FALSE(borders["parameters"]["drop_open_borders"].get<bool>());
  EXPECT_EQ(borders["report"]["border_lines"].get<int>(), 0);
  // Placed, the lines lie on the edges between the samples; through the samples they lie inside
  // the faces (measured: 0.14 and 0.86 spacings).
  const double spacing = all["report"]["spacing"].get<double>();
  const double placed = mean_distance_to_box_edges(all, size / 2, 2 * spacing);
  const double through = mean_distance_to_box_edges(none, size / 2, 2 * spacing);
  EXPECT_LT(placed, 0.25 * spacing) << through / spacing;
  EXPECT_GT(through, 3 * placed) << placed / spacing << " " << through / spacing;
  // The paper's slabs have none of these stages: the parameters say so whatever the flags.
  r = run_cli("-q features " + path("box.ply") + " -o " + path("xy") + " --no-svg --axes xy");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json xy = read("xy");
  EXPECT_FALSE(xy["parameters"]["place_on_crease"].get<bool>());
  EXPECT_FALSE(xy["parameters"]["split_lands"].get<bool>());
}

TEST_F(Cli, FeaturesOnAPlaneGiveEmptyValidFiles) {
  std::string grid;
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 60; ++i) grid += std::to_string(i * 0.5) + " " + std::to_string(j * 0.5) + " 0\n";
  write_text("plane.xyz", grid);
  const CliRun r = run_cli("features " + path("plane.xyz") + " -o " + path("out") + " --dxf");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(path("out") + "/lines.json");
  const auto json = nlohmann::json::parse(in);
  EXPECT_TRUE(json["lines"].empty());
  EXPECT_TRUE(fs::exists(path("out") + "/illustration.svg"));
}

TEST_F(Cli, FeaturesMeasureTheNoiseAndTakeItOutOnlyWhereThereIsSome) {
  // A plane sampled on a 0.5 grid, every point moved off it by a normal random offset: the
  // noise is measured near its true value and the points are denoised; the clean grid is not.
  std::mt19937_64 random(3);
  std::normal_distribution<double> normal(0, 0.4);
  std::string noisy, clean;
  for (int j = 0; j < 80; ++j)
    for (int i = 0; i < 80; ++i) {
      noisy += std::to_string(i * 0.5) + " " + std::to_string(j * 0.5) + " " + std::to_string(normal(random)) + "\n";
      clean += std::to_string(i * 0.5) + " " + std::to_string(j * 0.5) + " 0\n";
    }
  write_text("noisy.xyz", noisy);
  write_text("clean.xyz", clean);
  auto parameters = [&](const std::string& folder) {
    std::ifstream in(path(folder) + "/lines.json");
    return nlohmann::json::parse(in)["parameters"];
  };
  CliRun r = run_cli("features " + path("noisy.xyz") + " -o " + path("noisy") + " --no-svg");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(parameters("noisy")["denoised"].get<bool>());
  EXPECT_NEAR(parameters("noisy")["noise_sigma"].get<double>(), 0.4, 0.06);
  r = run_cli("features " + path("clean.xyz") + " -o " + path("clean") + " --no-svg");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(parameters("clean")["denoised"].get<bool>());
  EXPECT_LT(parameters("clean")["noise_sigma"].get<double>(), 0.01);
  r = run_cli("features " + path("noisy.xyz") + " -o " + path("kept") + " --no-svg --no-denoise");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(parameters("kept")["denoised"].get<bool>());
  r = run_cli("features " + path("clean.xyz") + " -o " + path("given") + " --no-svg --noise 0.3");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(parameters("given")["denoised"].get<bool>());
  EXPECT_DOUBLE_EQ(parameters("given")["noise_sigma"].get<double>(), 0.3);
  r = run_cli("features " + path("clean.xyz") + " -o " + path("bad") + " --noise -1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--noise"), std::string::npos) << r.out;
}

TEST_F(Cli, FeaturesOnDegenerateCloudsGiveMessagesOrEmptyResults) {
  // Points on a line: no surface, so no curvature anywhere: a warning and empty, valid files.
  std::string line, dups;
  for (int i = 0; i < 500; ++i) line += std::to_string(0.1 * i) + " " + std::to_string(0.2 * i) + " " + std::to_string(0.3 * i) + "\n";
  write_text("line.xyz", line);
  CliRun r = run_cli("features " + path("line.xyz") + " -o " + path("line"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no point has a curvature estimate"), std::string::npos) << r.out;
  std::ifstream in(path("line") + "/lines.json");
  EXPECT_TRUE(nlohmann::json::parse(in)["lines"].empty());
  // Every point three times (a merged scan): the spacing ignores the copies, the plane gives no lines.
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 30; ++i) dups += std::to_string(0.5 * i) + " " + std::to_string(0.5 * j) + " 0\n";
  write_text("dups.xyz", dups);
  r = run_cli("features " + path("dups.xyz") + " -o " + path("dups"));
  ASSERT_EQ(r.code, 0) << r.out;
  // All points at one place: no spacing at all, a clear error.
  write_text("same.xyz", std::string(40, ' ') + "\n" + [] {
    std::string t;
    for (int i = 0; i < 40; ++i) t += "1 2 3\n";
    return t;
  }());
  r = run_cli("features " + path("same.xyz") + " -o " + path("same"));
  EXPECT_EQ(r.code, 2) << r.out;
}
