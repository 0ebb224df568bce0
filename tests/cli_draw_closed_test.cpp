// `cloudcurves draw` reads "closed" per polyline of DESIGN.json and writes closed curves closed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_run.h"
#include "support/temp_dir.h"

namespace cloudcurves::test {
namespace {

TEST(CliDrawClosed, ClosedPolylinesComeBackClosed) {
  TempDir dir;
  std::ostringstream grid;  // the plane z = 0, a unit grid over [0, 40]^2
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) grid << i << ' ' << j << " 0\n";
  const std::string cloud = dir.write("plane.xyz", grid.str());
  const std::string design = dir.write("design.json", R"({"polylines": [
      {"id": "loop", "closed": true, "vertices": [[5, 5, 3], [35, 5, 3], [20, 30, 3]], "direction": [0, 0, -1]},
      {"id": "open", "vertices": [[5, 35, 3], [35, 35, 3]], "direction": [0, 0, -1]}]})");
  CliRun r = run_cli("draw " + cloud + " --design " + design + " --mode explicit -o " + dir.path("c.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(read_text(dir.path("c.json")));
  ASSERT_EQ(j["curves"].size(), 2u);
  EXPECT_EQ(j["curves"][0]["closed"], true);
  EXPECT_EQ(j["curves"][1]["closed"], false);
  EXPECT_EQ(j["curves"][0]["points"].front(), j["curves"][0]["points"].back());

  r = run_cli("draw " + cloud + " --design " + design + " --mode explicit -o " + dir.path("c.obj"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::istringstream obj(read_text(dir.path("c.obj")));
  std::vector<std::vector<long>> l_records;
  for (std::string line; std::getline(obj, line);) {
    if (line.rfind("l ", 0) != 0) continue;
    std::istringstream in(line.substr(2));
    l_records.emplace_back();
    for (long k; in >> k;) l_records.back().push_back(k);
  }
  ASSERT_EQ(l_records.size(), 2u);
  EXPECT_EQ(l_records[0].front(), l_records[0].back());  // the loop ends on its first index
  EXPECT_EQ(l_records[0].size(), 3u * 16u + 1u);           // 3 edges of 16 pieces, closed
  EXPECT_NE(l_records[1].front(), l_records[1].back());

  const std::string bad = dir.write("bad.json", R"({"polylines": [
      {"closed": "yes", "vertices": [[5, 5, 3], [35, 5, 3], [20, 30, 3]], "direction": [0, 0, -1]}]})");
  r = run_cli("draw " + cloud + " --design " + bad + " -o " + dir.path("d.obj"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/polylines/0/closed"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cloudcurves::test
