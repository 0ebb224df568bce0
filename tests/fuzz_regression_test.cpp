// Replays every input the fuzzers ever crashed on (tests/data/fuzz/<format>/) and every fuzz seed
// (fuzz/corpus/<format>/): each must read to a valid non-empty cloud of finite points or throw
// cloudcurves::Error, nothing else. Folders that do not exist yet are skipped.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

struct Folder {
  const char* name;
  CloudFormat format;
};
constexpr Folder kFolders[] = {{"ply", CloudFormat::ply},
                               {"pcd", CloudFormat::pcd},
                               {"xyz", CloudFormat::xyz},
                               {"off", CloudFormat::off},
                               {"obj", CloudFormat::obj}};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Reads `file` from memory as `format`; true when it gave a cloud, false when it threw Error.
// Any other exception fails the test (and is rethrown by gtest as an uncaught one otherwise).
bool replay(const fs::path& file, CloudFormat format) {
  std::ifstream f(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << f.rdbuf();
  std::istringstream in(bytes.str(), std::ios::binary);
  ReadResult r;
  try {
    r = read_cloud(in, format, file.filename().string(), {});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos)
        << file << ": the message does not name the input: " << e.what();
    return false;
  } catch (const std::exception& e) {
    ADD_FAILURE() << file << ": threw something other than cloudcurves::Error: " << e.what();
    return false;
  }
  EXPECT_FALSE(r.cloud.empty()) << file;
  std::size_t bad = 0;
  for (const auto& p : r.cloud.points) bad += !p.allFinite();
  EXPECT_EQ(bad, 0u) << file << ": non-finite points in the cloud";
  EXPECT_NO_THROW(r.cloud.validate()) << file;
  return true;
}

std::size_t replay_all(const fs::path& root) {
  std::size_t n = 0;
  for (const Folder& folder : kFolders)
    for (const fs::path& file : files_in(root / folder.name)) {
      SCOPED_TRACE(file.string());
      replay(file, folder.format);
      ++n;
    }
  return n;
}

// CLOUDCURVES_TEST_DATA "/../../fuzz/corpus", resolved without needing tests/data to exist.
fs::path seeds_root() { return (fs::path(CLOUDCURVES_TEST_DATA) / ".." / ".." / "fuzz" / "corpus").lexically_normal(); }

}  // namespace

TEST(FuzzRegression, CrashersReadOrThrowError) {
  const fs::path root = fs::path(CLOUDCURVES_TEST_DATA) / "fuzz";
  EXPECT_GE(replay_all(root), 13u);  // the PLY and PCD cases below at least
}

// The hostile inputs in tests/data/fuzz/{ply,pcd} (hand-made: the fuzzers found no crash, see
// docs/formats.md) with their known outcome: a point count, or 0 for an Error naming the cause.
TEST(FuzzRegression, HostileInputsGiveKnownAnswers) {
  struct Expect {
    const char* file;
    std::size_t points;
    const char* message;
  };
  const Expect expected[] = {
      {"ply/huge_vertex_count_binary.ply", 0, "huge_vertex_count_binary.ply: byte 124: the header declares 4000000000"},
      {"ply/huge_face_count_before_vertex.ply", 0, "byte 174: the header declares 18446744073709551615 'face'"},
      {"ply/empty_element_huge_count.ply", 1, ""},
      {"ply/huge_list_length_ascii.ply", 0, "line 9: too few values: list 'n'"},
      {"ply/coordinate_beyond_float_range.ply", 1, ""},
      {"ply/huge_ascii_vertex_count.ply", 0, "line 9: file ends after 1 of the 999999999999999 vertices"},
      {"pcd/lzf_ratio_lie.pcd", 0, "byte 118: compressed size 2 cannot hold 1200000 bytes"},
      {"pcd/compressed_size_beyond_file.pcd", 0, "byte 108: compressed size 4000000000 reaches beyond"},
      {"pcd/width_height_overflow.pcd", 0, "line 7: WIDTH * HEIGHT = 4294967296 * 4294967296 overflows"},
      {"pcd/huge_points_binary.pcd", 0, "byte 106: the header declares 16000000000000000000 points"},
      {"pcd/count_too_large.pcd", 0, "line 5: COUNT '4294967296'"},
      {"pcd/coordinate_beyond_float_range.pcd", 1, ""},
      {"pcd/corrupt_lzf_back_reference.pcd", 0, "byte 116: LZF decompression failed"}};
  const fs::path root = fs::path(CLOUDCURVES_TEST_DATA) / "fuzz";
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.file);
    std::ifstream f(root / e.file, std::ios::binary);
    ASSERT_TRUE(f) << "missing file";
    const CloudFormat format = std::string(e.file).rfind("ply/", 0) == 0 ? CloudFormat::ply : CloudFormat::pcd;
    const std::string name = fs::path(e.file).filename().string();
    if (e.points == 0) {
      try {
        read_cloud(f, format, name);
        ADD_FAILURE() << "no error";
      } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find(e.message), std::string::npos) << err.what();
      }
    } else {
      const auto r = read_cloud(f, format, name);
      EXPECT_EQ(r.cloud.size(), e.points);
      EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
    }
  }
}

TEST(FuzzRegression, SeedsReadOrThrowError) {
  const fs::path root = seeds_root();
  ASSERT_GE(files_in(root / "ply").size(), 4u);
  ASSERT_GE(files_in(root / "pcd").size(), 4u);
  replay_all(root);
}

// The seeds are meant to be valid files except where named so: these must read, with these sizes.
TEST(FuzzRegression, ValidSeedsGiveTheirPoints) {
  const fs::path root = seeds_root();
  struct Expect {
    const char* file;
    CloudFormat format;
    std::size_t points;
  };
  const Expect expected[] = {{"ply/ascii_xyz.ply", CloudFormat::ply, 2},
                             {"ply/ascii_full_crlf.ply", CloudFormat::ply, 2},
                             {"ply/binary_le_full.ply", CloudFormat::ply, 4},
                             {"ply/binary_be_mixed_lists.ply", CloudFormat::ply, 3},
                             {"ply/binary_le_float_colours.ply", CloudFormat::ply, 2},
                             {"pcd/ascii_xyz.pcd", CloudFormat::pcd, 2},
                             {"pcd/ascii_rgb_intensity.pcd", CloudFormat::pcd, 2},
                             {"pcd/binary_organized.pcd", CloudFormat::pcd, 3},
                             {"pcd/binary_compressed.pcd", CloudFormat::pcd, 5},
                             {"pcd/binary_f8_ints.pcd", CloudFormat::pcd, 1}};
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.file);
    std::ifstream f(root / e.file, std::ios::binary);
    ASSERT_TRUE(f) << "missing seed";
    EXPECT_EQ(read_cloud(f, e.format, e.file).cloud.size(), e.points);
  }
}
