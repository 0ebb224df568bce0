// The command line's guarantees on files and options (docs/reliability.md): never over an input,
// the features folder whole or not at all, bounded lengths, finite numbers, messages that name the
// file and escape its bytes, georeferenced clouds whatever their first point.
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include "support/cli_run.h"
#include "support/temp_dir.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

using test::CliRun;
using test::read_text;
using test::run_cli;
using test::TempDir;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

std::map<std::string, std::string> folder_contents(const std::string& folder) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(folder)) files[e.path().filename().string()] = read_text(e.path().string());
  return files;
}

std::set<std::string> entries(const std::string& folder) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) names.insert(e.path().filename().string());
  return names;
}

std::size_t line_count(const std::string& lines_json) {
  return nlohmann::json::parse(read_text(lines_json))["lines"].size();
}

// The program under a shell `prefix` (ulimit, trap), output and code as run_cli gives them.
CliRun run_cli_under(const std::string& prefix, const std::string& args) {
  const std::string command = "bash -c '" + prefix + "; exec " + std::string(CLOUDCURVES_CLI) + " " + args + "' 2>&1";
  CliRun r;
  FILE* pipe = popen(command.c_str(), "r");
  char buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, got);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class CliReliability : public ::testing::Test {
 protected:
  std::string stone(std::size_t points = 20000) {
    const std::string path = dir_.path("stone" + std::to_string(points) + ".ply");
    if (!fs::exists(path)) {
      const CliRun r = run_cli("sample stone -q -n " + std::to_string(points) + " -o " + path);
      EXPECT_EQ(r.code, 0) << r.out;
    }
    return path;
  }
  TempDir dir_;
};

}  // namespace

TEST_F(CliReliability, ScaleMustBeFiniteAndGiveAPageOfSaneSize) {
  const std::string cloud = stone(), out = dir_.path("f");
  CliRun r = run_cli("features " + cloud + " -o " + out + " --scale nan");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "--scale: nan is not a finite number");
  r = run_cli("features " + cloud + " -o " + out + " --scale 1e308");  // once viewBox="0 0 0 0", exit 0
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "--scale 1e+308 draws");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(entries(dir_.path("")), std::set<std::string>{fs::path(cloud).filename().string()});
}

TEST_F(CliReliability, SeedMustBeAnUnsignedInteger) {
  CliRun r = run_cli("sample patch -n 10 --seed -1 -o " + dir_.path("p.ply"));  // once 2^64-1
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "--seed: -1 is not an unsigned integer");
  EXPECT_FALSE(fs::exists(dir_.path("p.ply")));
  r = run_cli("sample patch -q -n 10 --seed 18446744073709551615 -o " + dir_.path("p.ply"));
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST_F(CliReliability, AFolderGivenAsAFileIsCalledAFolder) {
  fs::create_directory(dir_.path("design"));
  const CliRun r = run_cli("draw " + stone() + " --design " + dir_.path("design") + " -o " + dir_.path("d.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, dir_.path("design") + ": is a folder, not a file");
}

TEST_F(CliReliability, EstimatorErrorsNameTheFile) {
  const std::string tiny = dir_.write("tiny.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0.5\n0.5 0.5 2\n");
  CliRun r = run_cli("curvature " + tiny + " -o " + dir_.path("k.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "error: " + tiny + ": estimate_curvature: neighbours=30");
  r = run_cli("features " + tiny + " -o " + dir_.path("f") + " --keep-outliers");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "error: " + tiny + ": ");
}

TEST_F(CliReliability, BytesFromFilesAreEscapedInMessages) {
  const std::string bad = dir_.write("bad.xyz", "1 2 3\n4 5 \x1b[31mred\x1b]0;owned\x07\n");
  const CliRun r = run_cli("info " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.out, "'\\x1b[31mred\\x1b]0;owned\\x07' in column 3 is not a number");
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "a raw escape reached the terminal";
  EXPECT_EQ(r.out.find('\x07'), std::string::npos);
}

TEST_F(CliReliability, RangeMessagesPrintTheirBoundsCompactly) {
  const std::string cloud = stone(), out = " -o " + dir_.path("f");
  for (const auto& [args, bound] : std::vector<std::pair<std::string, std::string>>{
           {"features " + cloud + out + " --bend 20", "--bend: 20 is outside [0, 10]"},
           {"features " + cloud + out + " --slice -1", "--slice: -1 is outside (0, 100]"},
           {"features " + cloud + out + " --sigma -2", "--sigma: -2 is outside [0, inf)"},
           {"curvature " + cloud + out + ".ply --angle 500", "--angle: 500 is outside [0, 179]"},
           {"project " + cloud + " --rays r.json" + out + ".json --eps -1", "--eps: -1 is outside (0, inf)"}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_HAS(r.out, bound);
    EXPECT_EQ(r.out.find("179769313486"), std::string::npos) << "DBL_MAX printed in full: " << r.out;
  }
}

TEST_F(CliReliability, NoCommandWritesOverAnInput) {
  const std::string cloud = stone(2000);
  const std::string before = read_text(cloud);
  const std::string rays = dir_.write("rays.json", R"({"rays": [{"p": [0, 0, 100], "n": [0, 0, -1]}]})");
  const std::string design = dir_.write("design.json", R"({"polylines": [{"vertices": [[0, 0, 100], [5, 0, 100]], "direction": [0, 0, -1]}]})");
  fs::create_hard_link(cloud, dir_.path("link.ply"));
  fs::create_directory(dir_.path("f"));
  fs::create_hard_link(dir_.path("design.json"), dir_.path("f/lines.json"));
  const std::string mesh = dir_.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const std::string& args : {
           "convert " + cloud + " " + cloud,
           "convert " + cloud + " " + dir_.path("link.ply"),              // a hard link: the same file
           "convert " + cloud + " " + dir_.path(".") + "/" + fs::path(cloud).filename().string(),
           "draw " + cloud + " --design " + design + " -o " + cloud,  // once replaced the cloud silently
           "draw " + cloud + " --design " + design + " -o " + design,
           "project " + cloud + " --rays " + rays + " -o " + rays,
           "curvature " + cloud + " -o " + dir_.path("link.ply"),
           "sample mesh --mesh " + mesh + " -o " + mesh,
           "sample stone -n 100 -o " + dir_.path("s.obj") + " --ridges " + dir_.path("s.obj"),
           "features " + dir_.path("f/lines.json") + " -o " + dir_.path("f")}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_TRUE(r.out.find("refusing to replace an input") != std::string::npos ||
                r.out.find("are the same file") != std::string::npos)
        << args << "\n" << r.out;
  }
  EXPECT_EQ(read_text(cloud), before);
  EXPECT_EQ(read_text(mesh), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_FALSE(fs::exists(dir_.path("s.obj")));
}

TEST_F(CliReliability, LengthOptionsAreBoundedAndNamed) {
  const std::string cloud = stone(), out = " -o " + dir_.path("f");
  for (const auto& [args, part] : std::vector<std::pair<std::string, std::string>>{
           {" --slice 1e9", "--slice: 1e9 is outside (0, 100]"},
           {" --slice 101", "--slice: 101 is outside (0, 100]"},
           {" --ring 6 1e9", "--ring 6 1e+09: OUTER must exceed INNER and be at most 50 spacings"},
           {" --ring 12 6", "--ring 12 6: OUTER must exceed INNER"}}) {
    const CliRun r = run_cli("features " + cloud + out + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_HAS(r.out, part);
  }
  // The neighbour lists grow with --neighbours x points: refused before any work past ~1 GB.
  const std::string big = stone(300000);
  CliRun r = run_cli("curvature " + big + " --neighbours 1000 -o " + dir_.path("k.ply"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_HAS(r.out, "--neighbours 1000 for 300000 points needs about 1 GB of neighbour lists; at most 894");
  r = run_cli("features " + big + out + " --neighbours 1000");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_HAS(r.out, "--neighbours 1000");
  EXPECT_FALSE(fs::exists(dir_.path("f")));
}

TEST_F(CliReliability, AFeaturesRunThatFailsLeavesTheOldFolderWhole) {
  const std::string cloud = stone(), out = dir_.path("f");
  ASSERT_EQ(run_cli("features -q " + cloud + " -o " + out + " --dxf").code, 0);
  const auto old_run = folder_contents(out);
  ASSERT_EQ(old_run.size(), 5u);
  // The second run writes ridges.obj first, then the larger lines.json: a file size limit between
  // the two fails it halfway, as a full disk would (the old per-file renames left a mix).
  ASSERT_EQ(run_cli("features -q " + cloud + " -o " + dir_.path("probe") + " --min-line 30").code, 0);
  const auto sizes = [&](const char* name) { return fs::file_size(dir_.path("probe") + "/" + name); };
  ASSERT_LT(sizes("ridges.obj") + 8192, sizes("lines.json"));
  const std::size_t limit_kb = (sizes("ridges.obj") + sizes("lines.json")) / 2 / 1024;
  const CliRun r = run_cli_under("trap \"\" XFSZ; ulimit -f " + std::to_string(limit_kb),
                                 "features -q " + cloud + " -o " + out + " --min-line 30");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_HAS(r.out, "write failed");
  EXPECT_EQ(folder_contents(out), old_run);
  EXPECT_EQ(entries(dir_.path("")), (std::set<std::string>{fs::path(cloud).filename().string(), "f", "probe"}));
  // And a run that succeeds replaces the whole folder: no lines.dxf of the earlier run.
  ASSERT_EQ(run_cli("features -q " + cloud + " -o " + out + " --min-line 30").code, 0);
  EXPECT_EQ(folder_contents(out), folder_contents(dir_.path("probe")));
}

TEST_F(CliReliability, AGeoreferencedCloudWhoseFirstPointIsZeroStillHasLines) {
  // The stone in metres moved to UTM-like coordinates, with 0 0 0 first (a common export
  // default): the origin used to be that first point, float32 then held the stone in 0.5 m steps,
  // and features found no line at all, exit 0.
  const ReadResult r = read_cloud(stone());
  std::string plain_text = "x y z\n", text = "x y z\n0 0 0\n";
  char line[96];
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Vec3d p = r.cloud.world(i) * 0.001, q = p + Vec3d(651234.0, 5402311.0, 250.0);
    std::snprintf(line, sizeof line, "%.7f %.7f %.7f\n", p.x(), p.y(), p.z());
    plain_text += line;
    std::snprintf(line, sizeof line, "%.7f %.7f %.7f\n", q.x(), q.y(), q.z());
    text += line;
  }
  const std::string cloud = dir_.write("plain.xyz", plain_text), geo = dir_.write("geo.xyz", text);
  ASSERT_EQ(run_cli("features -q --no-svg " + cloud + " -o " + dir_.path("plain")).code, 0);
  const CliRun run = run_cli("features -q --no-svg " + geo + " -o " + dir_.path("geo"));
  ASSERT_EQ(run.code, 0) << run.out;
  const std::size_t plain = line_count(dir_.path("plain/lines.json")), shifted = line_count(dir_.path("geo/lines.json"));
  ASSERT_GT(plain, 10u);
  EXPECT_GT(shifted, plain * 7 / 10);
  EXPECT_LT(shifted, plain * 13 / 10);
}

TEST_F(CliReliability, ConvertSaysWhatTheTargetFormatLeavesOut) {
  const std::string cloud = dir_.write("c.xyz", "x y z nx ny nz red green blue intensity k1\n"
                                                "1 2 3 0 0 1 255 0 10 7 0.5\n4 5 6 1 0 0 1 2 3 8 0.25\n");
  CliRun r = run_cli("convert " + cloud + " " + dir_.path("c.off"));
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.out, "c.off: OFF cannot hold normals, colours, 2 scalar field(s); left out");
  r = run_cli("convert " + cloud + " " + dir_.path("c.pts"));
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.out, "c.pts: PTS cannot hold normals, 1 scalar field(s); left out");
  EXPECT_EQ(read_text(dir_.path("c.pts")), "2\n1 2 3 7 255 0 10\n4 5 6 8 1 2 3\n");  // Leica's layout
}
