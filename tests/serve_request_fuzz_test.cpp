// Replays the server request fuzzer's seeds (fuzz/corpus/server_request/) and the inputs kept
// from it and made by hand (tests/data/fuzz/server_request/) through its property
// (fuzz/server_request_check.h), so the suite checks them on every run without clang.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "../fuzz/server_request_check.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

void replay(const fs::path& dir, std::size_t at_least) {
  const std::vector<fs::path> files = files_in(dir);
  EXPECT_GE(files.size(), at_least) << dir;
  for (const fs::path& file : files) {
    const std::string input = bytes_of(file);
    EXPECT_EQ(cloudcurves::fuzz::check_server_request(reinterpret_cast<const std::uint8_t*>(input.data()), input.size()), "")
        << file;
  }
}

}  // namespace

TEST(ServeRequestFuzz, SeedsKeepTheProperty) { replay(fs::path(CLOUDCURVES_TEST_DATA) / "../../fuzz/corpus/server_request", 10); }

TEST(ServeRequestFuzz, KeptAndHandMadeInputsKeepTheProperty) {
  replay(fs::path(CLOUDCURVES_TEST_DATA) / "fuzz/server_request", 10);
}

TEST(ServeRequestFuzz, ThePropertyCatchesAPointerThatIsNotInTheDocument) {
  // The check itself: a refusal must point into the document.
  const nlohmann::json doc = {{"camera", {{"view", {1}}}}, {"polylines", {{{"pixels", {{1, 1}}}}}}};
  EXPECT_TRUE(cloudcurves::fuzz::resolves(doc, "/camera/view"));
  EXPECT_TRUE(cloudcurves::fuzz::resolves(doc, "/polylines/0/pixels"));
  EXPECT_FALSE(cloudcurves::fuzz::resolves(doc, "/polylines/0/camera/view"));
  EXPECT_FALSE(cloudcurves::fuzz::resolves(doc, "/polylines/1"));
  EXPECT_FALSE(cloudcurves::fuzz::resolves(doc, "camera"));  // not a pointer
}
