// `cloudcurves serve` as started from the command line: the address it prints carries the run's
// token, which --token or CLOUDCURVES_TOKEN fix and --no-token removes.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

#include "support/cli_run.h"
#include "support/temp_dir.h"

using namespace cloudcurves::test;

namespace {

// A 10 x 10 grid on the plane z = 0.
std::string grid_cloud(const TempDir& dir) {
  std::string text;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) text += std::to_string(i) + " " + std::to_string(j) + " 0\n";
  return dir.write("grid.xyz", text);
}

// Starts `ENV cloudcurves serve CLOUD --port 0 ARGS`, returns the line it prints, and stops it.
std::string served_line(const std::string& cloud, const std::string& args, const std::string& env = "") {
  // The shell prints its pid and then becomes the server, so the test can stop it.
  const std::string command = "sh -c 'echo $$; exec env " + env + " " + CLOUDCURVES_CLI + " serve " + cloud +
                              " --port 0 " + args + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {};
  char pid[32] = "", line[4096] = "";
  if (std::fgets(pid, sizeof pid, pipe) == nullptr || std::fgets(line, sizeof line, pipe) == nullptr) line[0] = '\0';
  if (std::atoi(pid) > 0) kill(std::atoi(pid), SIGTERM);
  pclose(pipe);
  return line;
}

}  // namespace

TEST(ServeCli, PrintsAnAddressWithARandomToken) {
  TempDir dir;
  const std::string cloud = grid_cloud(dir);
  const std::string a = served_line(cloud, ""), b = served_line(cloud, "");
  const std::regex address("at http://127\\.0\\.0\\.1:[0-9]+/\\?token=([0-9a-f]{48}) ");
  std::smatch ma, mb;
  ASSERT_TRUE(std::regex_search(a, ma, address)) << a;
  ASSERT_TRUE(std::regex_search(b, mb, address)) << b;
  EXPECT_NE(ma[1], mb[1]);  // one per run
}

TEST(ServeCli, TheTokenCanBeFixedOrTurnedOff) {
  TempDir dir;
  const std::string cloud = grid_cloud(dir);
  EXPECT_NE(served_line(cloud, "--token my.token-1").find("/?token=my.token-1 "), std::string::npos);
  EXPECT_NE(served_line(cloud, "", "CLOUDCURVES_TOKEN=from_env").find("/?token=from_env "), std::string::npos);
  const std::string open = served_line(cloud, "--no-token");
  EXPECT_TRUE(std::regex_search(open, std::regex("at http://127\\.0\\.0\\.1:[0-9]+/ "))) << open;
  // Refused before the cloud is read: a token that cannot go into an address, or both options.
  const CliRun bad = run_cli("serve " + cloud + " --port 0 --token 'a b'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--token"), std::string::npos) << bad.out;
  EXPECT_EQ(run_cli("serve " + cloud + " --port 0 --token x --no-token").code, 2);
}

TEST(ServeCli, DesignPreloadsTheCurvesOrStopsTheStart) {
  TempDir dir;
  const std::string cloud = grid_cloud(dir);
  const std::string good = dir.write("design.json", R"({"polylines": [{"vertices": [[1, 1, 3], [8, 6, 3]], "direction": [0, 0, -1]}]})");
  // stderr's count line comes first, then the address.
  const std::string line = served_line(cloud, "--design " + good);
  EXPECT_NE(line.find("1 curve(s) from " + good), std::string::npos) << line;
  const std::string bad = dir.write("bad.json", R"({"polylines": [{"vertices": [[1, 1]], "direction": [0, 0, -1]}]})");
  const CliRun refused = run_cli("serve " + cloud + " --port 0 --design " + bad);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.out.find("bad.json: /polylines/0/vertices/0"), std::string::npos) << refused.out;
  const CliRun missing = run_cli("serve " + cloud + " --port 0 --design " + dir.path("none.json"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("none.json"), std::string::npos) << missing.out;
}
