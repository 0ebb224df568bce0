// `cloudcurves curvature` end to end: the fields it writes, their order and values on a sphere,
// other formats, refusals with exit code 2 and no partial output. (A file of its own beside
// cli_test.cpp, with the same way of running the program.)
#include <cloudcurves/io/cloud_io.h>
#include "support/analytic.h"
#include <gtest/gtest.h>

#include "support/cli_run.h"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace cloudcurves;

namespace {

using cloudcurves::test::CliRun;
using cloudcurves::test::run_cli;

class CurvatureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cloudcurves_curvature_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A sphere of radius 5 in a shuffled (sampler) order, with a scalar field to carry along.
    sample::SampleOptions o;
    o.points = 8000;
    o.seed = 4;
    sphere_ = sample::sample_sphere(5, o);
    std::vector<float> id(sphere_.size());
    for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<float>(i);
    sphere_.set_field("id", id);
    write_cloud(path("sphere.ply"), sphere_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::size_t files_in_dir() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {})); }
  fs::path dir_;
  Cloud sphere_;
};

}  // namespace

TEST_F(CurvatureCli, WritesTheFieldsInTheInputOrder) {
  const CliRun r = run_cli("curvature " + path("sphere.ply") + " -o " + path("out.ply") + " --timings");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("curvature at 8000 points: ok 8000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seconds: read"), std::string::npos) << r.out;
  const Cloud out = read_cloud(path("out.ply")).cloud;
  ASSERT_EQ(out.size(), sphere_.size());
  ASSERT_TRUE(out.has_normals());
  for (const char* name : {"id", "k1", "k2", "d1x", "d1y", "d1z", "d2x", "d2y", "d2z", "sp", "status"})
    ASSERT_NE(out.field(name), nullptr) << name;
  const auto& k1 = out.field("k1")->values;
  const auto& k2 = out.field("k2")->values;
  std::vector<double> mean;
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out.points[i], sphere_.points[i]) << i;             // original positions, original order
    ASSERT_EQ(out.field("id")->values[i], static_cast<float>(i));  // fields follow their points
    ASSERT_GE(k1[i], k2[i]);
    ASSERT_GT(out.normals[i].dot(out.points[i]), 0.f);  // outward
    const Vec3f d1(out.field("d1x")->values[i], out.field("d1y")->values[i], out.field("d1z")->values[i]);
    ASSERT_NEAR(d1.norm(), 1.f, 1e-5f);
    ASSERT_LT(std::abs(d1.dot(out.normals[i])), 1e-4f);
    ASSERT_EQ(out.field("status")->values[i], 0.f);
    ASSERT_GT(out.field("sp")->values[i], 0.f);
    mean.push_back(0.5 * (k1[i] + k2[i]));
  }
  std::nth_element(mean.begin(), mean.begin() + mean.size() / 2, mean.end());
  EXPECT_NEAR(mean[mean.size() / 2], 0.2, 0.06 * 0.2);  // 1/R with the default smoothing
}

TEST_F(CurvatureCli, OptionsReachTheLibraryAndOtherFormatsWork) {
  CliRun r = run_cli("curvature " + path("sphere.ply") + " -o " + path("out.xyz") +
                     " --neighbours 20 --angle 30 --smooth-iterations 0 -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "");  // quiet
  const Cloud xyz = read_cloud(path("out.xyz")).cloud;
  ASSERT_NE(xyz.field("k2"), nullptr);
  for (float k : xyz.field("k2")->values) ASSERT_NEAR(k, 0.2f, 0.02f * 0.2f);  // no smoothing: within 2%
  r = run_cli("curvature " + path("sphere.ply") + " -o " + path("out.pcd") + " --smoothing taubin --mu -0.6 " +
              "--orient viewpoint --viewpoint 0 0 0 -q");
  ASSERT_EQ(r.code, 0) << r.out;
  const Cloud pcd = read_cloud(path("out.pcd")).cloud;
  ASSERT_TRUE(pcd.has_normals());
  for (std::size_t i = 0; i < pcd.size(); ++i) ASSERT_LT(pcd.normals[i].dot(pcd.points[i]), 0.f);  // towards the centre
  write_cloud(path("with_normals.ply"), [&] {
    Cloud c = sphere_;
    c.normals.assign(c.size(), Vec3f(0, 0, 1));  // crude hints: the upper half's sign is right
    return c;
  }());
  r = run_cli("curvature " + path("with_normals.ply") + " -o " + path("hinted.ply") + " --orient input -q");
  ASSERT_EQ(r.code, 0) << r.out;
  const Cloud hinted = read_cloud(path("hinted.ply")).cloud;
  for (std::size_t i = 0; i < hinted.size(); ++i) ASSERT_GE(hinted.normals[i].z(), 0.f);
}

TEST_F(CurvatureCli, RefusesBadInputWithExitTwoAndNoOutput) {
  const std::size_t before = files_in_dir();
  for (const std::string& args :
       {"-o " + path("x.off"), "-o " + path("x.ply") + " --neighbours 2", "-o " + path("x.ply") + " --angle 200",
        "-o " + path("x.ply") + " --lambda 1.5", "-o " + path("x.ply") + " --smoothing taubin --mu -0.1",
        "-o " + path("x.ply") + " --orient input", "-o " + path("x.ply") + " --orient viewpoint",
        "-o " + path("x.ply") + " --viewpoint 1 2 3"}) {
    const CliRun r = run_cli("curvature " + path("sphere.ply") + " " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_FALSE(r.out.empty()) << args;  // a one-line reason (CLI11's for ranges, "error: ..." else)
  }
  CliRun r = run_cli("curvature " + path("missing.ply") + " -o " + path("x.ply"));
  EXPECT_EQ(r.code, 2);
  // Fewer points than neighbours + 1.
  Cloud few;
  for (int i = 0; i < 20; ++i) few.points.emplace_back(static_cast<float>(i % 5), static_cast<float>(i / 5), 0.f);
  write_cloud(path("few.ply"), few);
  r = run_cli("curvature " + path("few.ply") + " -o " + path("x.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("neighbours=30 needs at least 31 points, the cloud has 20"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("x.ply")));
  EXPECT_FALSE(fs::exists(path("x.off")));
  EXPECT_EQ(files_in_dir(), before + 1);  // few.ply only
  EXPECT_EQ(run_cli("curvature --help").code, 0);
}
