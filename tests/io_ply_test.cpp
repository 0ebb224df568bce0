// PLY reader and writer: hand-built fixtures in every encoding with exact expected values, every
// malformed-input error with the file and line/byte it must name, and round trips.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "support/temp_dir.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <streambuf>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

// A folder of its own for each test, removed afterwards.
using test::TempDir;

ReadResult read_ply(const std::string& data, const ReadOptions& options = {}) {
  std::istringstream in(data, std::ios::binary);
  return read_cloud(in, CloudFormat::ply, "mem.ply", options);
}

// The message of the Error reading `data` throws ("" and a test failure when it does not throw).
std::string error_of(const std::string& data, const ReadOptions& options = {}) {
  try {
    read_ply(data, options);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no cloudcurves::Error thrown";
  return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

// Binary records, little or big endian.
struct Bytes {
  bool big = false;
  std::string s;
  template <typename T>
  Bytes& operator()(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
    return *this;
  }
};

std::string header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\n" + body + "end_header\n";
}

const std::string kXyzFloat = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

// A streambuf that cannot seek, as a pipe: the reader cannot know the size in advance.
class PipeBuf : public std::streambuf {
 public:
  explicit PipeBuf(std::string data) : data_(std::move(data)) { setg(data_.data(), data_.data(), data_.data() + data_.size()); }

 private:
  std::string data_;
};

}  // namespace

TEST(PlyReader, AsciiExactValues) {
  const auto r = read_ply(header("ascii", "comment hand made\nobj_info scanner 1\n" + kXyzFloat) +
                          "1 2 3\n-1.5 0.25 1e2\n0 0 -7\n");
  ASSERT_EQ(r.cloud.size(), 3u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(r.cloud.points[1], Vec3f(-1.5f, 0.25f, 100));
  EXPECT_EQ(r.cloud.points[2], Vec3f(0, 0, -7));
  EXPECT_EQ(r.cloud.origin, Vec3d::Zero());
  EXPECT_EQ(r.report.encoding, "ascii");
  EXPECT_EQ(r.report.format, CloudFormat::ply);
  EXPECT_EQ(r.report.faces, 0u);
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_FALSE(r.cloud.has_colours());
  EXPECT_TRUE(r.cloud.fields.empty());
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(PlyReader, CrLfHeaderAndData) {
  const auto r = read_ply(
      "ply\r\nformat ascii 1.0\r\ncomment windows\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nend_header\r\n1 2 3\r\n4 5 6\r\n");
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
}

TEST(PlyReader, BinaryCrLfHeader) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f);
  const auto r = read_ply("ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\nproperty float x\r\n"
                          "property float y\r\nproperty float z\r\nend_header\r\n" + b.s);
  ASSERT_EQ(r.cloud.size(), 1u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
}

TEST(PlyReader, BinaryLittleEndianFloat) {
  Bytes b;
  b(1.5f)(-2.0f)(3.25f)(0.0f)(1e3f)(-1e-3f)(7.0f)(8.0f)(9.0f);
  const auto r = read_ply(header("binary_little_endian", kXyzFloat) + b.s);
  ASSERT_EQ(r.cloud.size(), 3u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1.5f, -2, 3.25f));
  EXPECT_EQ(r.cloud.points[1], Vec3f(0, 1e3f, -1e-3f));
  EXPECT_EQ(r.cloud.points[2], Vec3f(7, 8, 9));
  EXPECT_EQ(r.report.encoding, "binary_little_endian");
}

TEST(PlyReader, BinaryBigEndianDouble) {
  Bytes b;
  b.big = true;
  b(0.125)(-2.5)(1e2)(3.0)(4.0)(5.0);
  const auto r = read_ply(
      header("binary_big_endian", "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n") + b.s);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(0.125f, -2.5f, 100));
  EXPECT_EQ(r.cloud.points[1], Vec3f(3, 4, 5));
  EXPECT_EQ(r.report.encoding, "binary_big_endian");
}

// Every type (both spellings), an odd property order, colours split around coordinates.
TEST(PlyReader, MixedTypesOddOrderBothEndians) {
  const std::string body =
      "element vertex 2\n"
      "property uchar red\nproperty float64 z\nproperty short intensity\nproperty float x\n"
      "property uint8 green\nproperty int32 y\nproperty char flag\nproperty ushort amplitude\n"
      "property uint label\nproperty int16 s16\nproperty uint16 u16\nproperty int sid\nproperty int8 tiny\n"
      "property uint32 big\nproperty float32 nx\nproperty float ny\nproperty double nz\nproperty uchar blue\n";
  for (bool big : {false, true}) {
    Bytes b;
    b.big = big;
    b(std::uint8_t{200})(-4.5)(std::int16_t{-300})(2.0f)(std::uint8_t{100})(std::int32_t{-70000})(std::int8_t{-3})
        (std::uint16_t{65000})(std::uint32_t{4000000})(std::int16_t{-2})(std::uint16_t{3})(std::int32_t{12})
        (std::int8_t{-128})(std::uint32_t{16777216})(0.0f)(0.0f)(2.0)(std::uint8_t{7});
    b(std::uint8_t{0})(1.0)(std::int16_t{1})(3.0f)(std::uint8_t{255})(std::int32_t{5})(std::int8_t{0})
        (std::uint16_t{0})(std::uint32_t{0})(std::int16_t{0})(std::uint16_t{0})(std::int32_t{0})(std::int8_t{0})
        (std::uint32_t{0})(3.0f)(0.0f)(4.0)(std::uint8_t{255});
    const auto r = read_ply(header(big ? "binary_big_endian" : "binary_little_endian", body) + b.s);
    ASSERT_EQ(r.cloud.size(), 2u);
    EXPECT_EQ(r.cloud.origin, Vec3d(0, -70000, 0));  // |y| > 1e4: a global shift
    EXPECT_EQ(r.cloud.world(0), Vec3d(2, -70000, -4.5));
    EXPECT_EQ(r.cloud.world(1), Vec3d(3, 5, 1));
    ASSERT_TRUE(r.cloud.has_colours());
    EXPECT_EQ(r.cloud.colours[0], (Rgb8{200, 100, 7}));
    EXPECT_EQ(r.cloud.colours[1], (Rgb8{0, 255, 255}));
    ASSERT_TRUE(r.cloud.has_normals());
    EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 0, 1));              // normalised
    EXPECT_EQ(r.cloud.normals[1], Vec3f(0.6f, 0, 0.8f));
    ASSERT_EQ(r.cloud.fields.size(), 9u);
    const char* names[] = {"intensity", "flag", "amplitude", "label", "s16", "u16", "sid", "tiny", "big"};
    const float first[] = {-300, -3, 65000, 4000000, -2, 3, 12, -128, 16777216};
    for (int i = 0; i < 9; ++i) {
      const ScalarField* f = r.cloud.field(names[i]);
      ASSERT_NE(f, nullptr) << names[i];
      EXPECT_EQ(f->values[0], first[i]) << names[i];
    }
    EXPECT_EQ(r.cloud.field("intensity")->values[1], 1);
  }
}

TEST(PlyReader, AsciiMixedTypesAndColours) {
  const auto r = read_ply(header("ascii",
                                 "element vertex 2\nproperty uchar r\nproperty uchar g\nproperty uchar b\n"
                                 "property float x\nproperty float y\nproperty float z\nproperty uchar alpha\n"
                                 "property float confidence\n") +
                          "10 20 30 1 2 3 255 0.5\n0 0 255 4 5 6 128 -1\n");
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{10, 20, 30}));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{0, 0, 255}));
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
  ASSERT_NE(r.cloud.field("alpha"), nullptr);
  EXPECT_EQ(r.cloud.field("alpha")->values, (std::vector<float>{255, 128}));
  EXPECT_EQ(r.cloud.field("confidence")->values, (std::vector<float>{0.5f, -1}));
}

TEST(PlyReader, FloatColoursAreScaledBy255) {
  Bytes b;
  b(0.0f)(0.0f)(0.0f)(1.0f)(0.5f)(0.0f);
  b(1.0f)(1.0f)(1.0f)(0.2f)(2.0f)(-1.0f);
  const auto r = read_ply(header("binary_little_endian",
                                 "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property float diffuse_red\nproperty float diffuse_green\nproperty float diffuse_blue\n") +
                          b.s);
  ASSERT_TRUE(r.cloud.has_colours());
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 128, 0}));  // 127.5 rounds up
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{51, 255, 0}));   // clamped to 0..255
}

TEST(PlyReader, UshortColoursSpanFullRange) {
  Bytes b;
  b(0.0f)(0.0f)(0.0f)(std::uint16_t{65535})(std::uint16_t{0})(std::uint16_t{257 * 100});
  const auto r = read_ply(header("binary_little_endian",
                                 "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property ushort red\nproperty ushort green\nproperty ushort blue\n") +
                          b.s);
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 0, 100}));
}

TEST(PlyReader, PclStyleNormalNamesAndCurvature) {
  const auto r = read_ply(header("ascii",
                                 "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property float normal_x\nproperty float normal_y\nproperty float normal_z\n"
                                 "property float curvature\n") +
                          "1 2 3 0 3 4 0.25\n");
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 0.6f, 0.8f));
  EXPECT_EQ(r.cloud.field("curvature")->values, std::vector<float>{0.25f});
}

TEST(PlyReader, ListPropertyInsideVertexIsSkipped) {
  const std::string body = "element vertex 2\nproperty float x\nproperty list uchar int neighbours\nproperty float y\n"
                           "property list ushort double extra\nproperty float z\nproperty float q\n";
  const auto a = read_ply(header("ascii", body) + "1 3 7 8 9 2 0 3 4\n5 0 6 1 2.5 7 8\n");
  ASSERT_EQ(a.cloud.size(), 2u);
  EXPECT_EQ(a.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(a.cloud.points[1], Vec3f(5, 6, 7));
  EXPECT_EQ(a.cloud.field("q")->values, (std::vector<float>{4, 8}));
  EXPECT_EQ(a.cloud.field("neighbours"), nullptr);
  for (bool big : {false, true}) {
    Bytes b;
    b.big = big;
    b(1.0f)(std::uint8_t{3})(std::int32_t{7})(std::int32_t{8})(std::int32_t{9})(2.0f)(std::uint16_t{0})(3.0f)(4.0f);
    b(5.0f)(std::uint8_t{0})(6.0f)(std::uint16_t{2})(2.5)(3.5)(7.0f)(8.0f);
    const auto r = read_ply(header(big ? "binary_big_endian" : "binary_little_endian", body) + b.s);
    ASSERT_EQ(r.cloud.size(), 2u);
    EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
    EXPECT_EQ(r.cloud.points[1], Vec3f(5, 6, 7));
    EXPECT_EQ(r.cloud.field("q")->values, (std::vector<float>{4, 8}));
  }
}

TEST(PlyReader, FaceElementBeforeVertexIsSkipped) {
  const std::string body = "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
                           "element edge 1\nproperty int a\nproperty int b\n" + kXyzFloat;
  const auto a = read_ply(header("ascii", body) + "3 0 1 2 9\n4 0 1 2 3 8\n0 1\n1 2 3\n4 5 6\n7 8 9\n");
  ASSERT_EQ(a.cloud.size(), 3u);
  EXPECT_EQ(a.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(a.cloud.points[2], Vec3f(7, 8, 9));
  EXPECT_EQ(a.report.faces, 2u);
  for (bool big : {false, true}) {
    Bytes b;
    b.big = big;
    b(std::uint8_t{3})(0)(1)(2)(std::uint8_t{9})(std::uint8_t{4})(0)(1)(2)(3)(std::uint8_t{8});
    b(0)(1);
    for (int i = 1; i <= 9; ++i) b(static_cast<float>(i));
    const auto r = read_ply(header(big ? "binary_big_endian" : "binary_little_endian", body) + b.s);
    ASSERT_EQ(r.cloud.size(), 3u);
    EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
    EXPECT_EQ(r.cloud.points[2], Vec3f(7, 8, 9));
    EXPECT_EQ(r.report.faces, 2u);
  }
}

TEST(PlyReader, FaceElementAfterVertexIsCountedNotRead) {
  const std::string body = kXyzFloat + "element face 5\nproperty list uchar int vertex_indices\n";
  // The face records are missing altogether: they are never read.
  const auto a = read_ply(header("ascii", body) + "1 2 3\n4 5 6\n7 8 9\n3 0 1 2\n");
  EXPECT_EQ(a.cloud.size(), 3u);
  EXPECT_EQ(a.report.faces, 5u);
  Bytes b;
  for (int i = 1; i <= 9; ++i) b(static_cast<float>(i));
  const auto r = read_ply(header("binary_little_endian", body) + b.s);
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
  EXPECT_EQ(r.report.faces, 5u);
}

TEST(PlyReader, NonFinitePointsAreDroppedWithOneWarning) {
  const std::string data = header("ascii", "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n") +
                           "1 2 3\nnan 0 0\n4 inf 6\n7 8 9\n";
  const auto r = read_ply(data);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(7, 8, 9));
  EXPECT_EQ(r.report.dropped_nonfinite, 2u);
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_HAS(r.report.warnings[0], "mem.ply");
  EXPECT_HAS(r.report.warnings[0], "2 point");

  ReadOptions strict;
  strict.strict = true;
  const std::string e = error_of(data, strict);
  EXPECT_HAS(e, "mem.ply: line 9");
  EXPECT_HAS(e, "non-finite");
}

TEST(PlyReader, BinaryNonFiniteDroppedOrRefused) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(std::numeric_limits<float>::quiet_NaN())(0.0f)(0.0f)(7.0f)(8.0f)(9.0f);
  const std::string data = header("binary_little_endian", kXyzFloat) + b.s;
  const auto r = read_ply(data);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(7, 8, 9));
  EXPECT_EQ(r.report.dropped_nonfinite, 1u);
  ReadOptions strict;
  strict.strict = true;
  const std::size_t second = header("binary_little_endian", kXyzFloat).size() + 12;
  EXPECT_HAS(error_of(data, strict), "mem.ply: byte " + std::to_string(second));
}

TEST(PlyReader, UnitNormalsAreKeptAsWritten) {
  // CloudCompare's quantised normals are unit to 1e-7, not to the last bit: normalising them again
  // changed their bits, so a file did not read back as written. Longer ones are still normalised.
  const float n[3] = {0.999998987f, 0.000977516f, 0.000977516f};
  char row[160];
  std::snprintf(row, sizeof row, "1 2 3 %.9g %.9g %.9g\n4 5 6 0 0 2\n", n[0], n[1], n[2]);
  const auto r = read_ply(header("ascii",
                                 "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property float nx\nproperty float ny\nproperty float nz\n") +
                          row);
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(n[0], n[1], n[2]));
  EXPECT_EQ(r.cloud.normals[1], Vec3f(0, 0, 1));
}

TEST(PlyReader, LargeCoordinatesGetAGlobalShift) {
  Bytes b;
  b(500123.25)(4100456.5)(120.0)(500124.25)(4100457.5)(121.0);
  const auto r = read_ply(
      header("binary_little_endian", "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n") + b.s);
  EXPECT_EQ(r.cloud.origin, Vec3d(500000, 4100000, 0));
  EXPECT_EQ(r.cloud.world(0), Vec3d(500123.25, 4100456.5, 120));
  EXPECT_EQ(r.cloud.world(1), Vec3d(500124.25, 4100457.5, 121));
}

TEST(PlyReader, ProgressIsReportedUpToOne) {
  std::string data = header("ascii", "element vertex 1000\nproperty float x\nproperty float y\nproperty float z\n");
  for (int i = 0; i < 1000; ++i) data += std::to_string(i) + " 0 0\n";
  std::vector<double> seen;
  ReadOptions options;
  options.progress = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "read");
    seen.push_back(f);
  };
  EXPECT_EQ(read_ply(data, options).cloud.size(), 1000u);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST(PlyReader, ExtraAsciiValuesWarnOnce) {
  const auto r = read_ply(header("ascii", kXyzFloat) + "1 2 3 4\n4 5 6 7\n7 8 9\n");
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_HAS(r.report.warnings[0], "mem.ply: line 8");
}

TEST(PlyReader, ReadsFromAFile) {
  TempDir dir;
  const std::string path = dir.path("scan.PLY");
  std::ofstream(path, std::ios::binary) << header("ascii", kXyzFloat) << "1 2 3\n4 5 6\n7 8 9\n";
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.points[2], Vec3f(7, 8, 9));
  EXPECT_EQ(r.report.bytes, fs::file_size(path));
}

// ---- malformed input: one clear Error naming the file and the line or byte ----

TEST(PlyReader, MissingMagic) {
  EXPECT_HAS(error_of("plx\nformat ascii 1.0\n"), "mem.ply: line 1");
  EXPECT_HAS(error_of("plx\nformat ascii 1.0\n"), "magic");
  EXPECT_HAS(error_of(""), "mem.ply: line 1");
  EXPECT_HAS(error_of("OFF\n3 0 0\n"), "magic");
}

TEST(PlyReader, UnknownFormat) {
  const std::string e = error_of("ply\nformat binary_middle_endian 1.0\n" + kXyzFloat + "end_header\n");
  EXPECT_HAS(e, "mem.ply: line 2");
  EXPECT_HAS(e, "binary_middle_endian");
}

TEST(PlyReader, MissingFormat) {
  EXPECT_HAS(error_of("ply\n" + kXyzFloat + "end_header\n1 2 3\n"), "mem.ply: line 6: header has no 'format'");
}

TEST(PlyReader, UnknownType) {
  const std::string e =
      error_of(header("ascii", "element vertex 1\nproperty float x\nproperty float128 y\nproperty float z\n"));
  EXPECT_HAS(e, "mem.ply: line 5");
  EXPECT_HAS(e, "unknown type 'float128'");
  EXPECT_HAS(error_of(header("ascii", "element vertex 1\nproperty list uchar vertex x\n")), "mem.ply: line 4");
  EXPECT_HAS(error_of(header("ascii", "element vertex 1\nproperty list float int x\n")), "not an integer type");
}

TEST(PlyReader, MissingEndHeader) {
  const std::string e = error_of("ply\nformat ascii 1.0\n" + kXyzFloat);
  EXPECT_HAS(e, "mem.ply: line 6");
  EXPECT_HAS(e, "end_header");
}

TEST(PlyReader, UnknownHeaderKeywordAndPropertyBeforeElement) {
  EXPECT_HAS(error_of(header("ascii", "elemnt vertex 1\n")), "mem.ply: line 3: unknown header keyword 'elemnt'");
  EXPECT_HAS(error_of(header("ascii", "property float x\n")), "mem.ply: line 3: 'property' before any 'element'");
  EXPECT_HAS(error_of(header("ascii", "element vertex -1\n")), "mem.ply: line 3");
  EXPECT_HAS(error_of(header("ascii", "element vertex 1 2\n")), "mem.ply: line 3");
}

TEST(PlyReader, TruncatedBinary) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(4.0f)(5.0f)(6.0f)(7.0f);
  const std::string h = header("binary_little_endian", kXyzFloat);
  // Seekable: refused before reading, at the first data byte.
  const std::string e = error_of(h + b.s);
  EXPECT_HAS(e, "mem.ply: byte " + std::to_string(h.size()));
  EXPECT_HAS(e, "3 'vertex' records");
  // A pipe: refused where the data ends.
  PipeBuf pipe(h + b.s);
  std::istream in(&pipe);
  try {
    read_cloud(in, CloudFormat::ply, "pipe.ply");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_HAS(err.what(), "pipe.ply: byte " + std::to_string(h.size() + 28));
    EXPECT_HAS(err.what(), "record 3 of the 3 'vertex' records");
  }
}

TEST(PlyReader, TruncatedBinaryInsideListElement) {
  Bytes b;
  b(std::uint8_t{3})(0)(1);  // a face with 3 indices, only 2 present
  const std::string h =
      header("binary_little_endian", "element face 1\nproperty list uchar int vertex_indices\n" + kXyzFloat);
  PipeBuf pipe(h + b.s);
  std::istream in(&pipe);
  try {
    read_cloud(in, CloudFormat::ply, "pipe.ply");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_HAS(err.what(), "pipe.ply: byte " + std::to_string(h.size() + 9));
    EXPECT_HAS(err.what(), "'face'");
  }
}

TEST(PlyReader, TruncatedAscii) {
  const std::string e = error_of(header("ascii", kXyzFloat) + "1 2 3\n4 5 6\n");
  EXPECT_HAS(e, "mem.ply: line 10");
  EXPECT_HAS(e, "2 of the 3 vertices");
  EXPECT_HAS(error_of(header("ascii", "element face 2\nproperty list uchar int v\n" + kXyzFloat) + "3 0 1 2\n"),
             "mem.ply: line 11: file ends inside 'face' record 2 of 2");
}

TEST(PlyReader, NonNumericToken) {
  const std::string e = error_of(header("ascii", kXyzFloat) + "1 2 3\n4 five 6\n7 8 9\n");
  EXPECT_HAS(e, "mem.ply: line 9");
  EXPECT_HAS(e, "'five' is not a number (property 'y')");
  EXPECT_HAS(error_of(header("ascii", kXyzFloat) + "1 2 3\n4 5 6\n7 8 9x\n"), "mem.ply: line 10");
}

TEST(PlyReader, TooFewTokensOnALine) {
  const std::string e = error_of(header("ascii", kXyzFloat) + "1 2 3\n4 5\n7 8 9\n");
  EXPECT_HAS(e, "mem.ply: line 9");
  EXPECT_HAS(e, "too few values");
  const std::string lst = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                          "property list uchar int n\n";
  EXPECT_HAS(error_of(header("ascii", lst) + "1 2 3 4 5 6\n"), "mem.ply: line 9: too few values: list 'n'");
  EXPECT_HAS(error_of(header("ascii", lst) + "1 2 3 -1\n"), "mem.ply: line 9: list length '-1'");
}

TEST(PlyReader, NoVertexElement) {
  const std::string e = error_of(header("ascii", "element point 1\nproperty float x\n") + "1\n");
  EXPECT_HAS(e, "mem.ply: line 5");
  EXPECT_HAS(e, "no 'vertex' element");
}

TEST(PlyReader, NoXyz) {
  const std::string e = error_of(header("ascii", "element vertex 1\nproperty float x\nproperty float y\n") + "1 2\n");
  EXPECT_HAS(e, "mem.ply: line 3");
  EXPECT_HAS(e, "'z'");
}

TEST(PlyReader, PropertyDeclaredTwice) {
  const std::string e = error_of(
      header("ascii", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float x\n"));
  EXPECT_HAS(e, "mem.ply: line 7");
  EXPECT_HAS(e, "'x' declared twice");
  const std::string same = error_of(header("ascii", kXyzFloat + "property uchar red\nproperty uchar diffuse_red\n"));
  EXPECT_HAS(same, "mem.ply: line 8");
  EXPECT_HAS(same, "diffuse_red");
  EXPECT_HAS(error_of(header("ascii", kXyzFloat + "element vertex 2\n")), "mem.ply: line 7: element 'vertex' declared twice");
}

TEST(PlyReader, AbsurdCountsFailWithoutAllocating) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f);
  const std::string h =
      header("binary_little_endian", "element vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\n");
  const std::string e = error_of(h + b.s);
  EXPECT_HAS(e, "mem.ply: byte " + std::to_string(h.size()));
  EXPECT_HAS(e, "4000000000 'vertex' records");
  // Counts whose product overflows 64 bits.
  EXPECT_HAS(error_of(header("binary_little_endian",
                             "element face 18446744073709551615\nproperty list uint int v\nproperty double q\n" +
                                 kXyzFloat) + b.s),
             "'face' records");
  // Ascii: the count lies, the data ends.
  EXPECT_HAS(error_of(header("ascii", "element vertex 999999999999\nproperty float x\nproperty float y\n"
                                      "property float z\n") + "1 2 3\n"),
             "mem.ply: line 9: file ends after 1 of the 999999999999 vertices");
  // An element without properties and a huge count takes no bytes and no time.
  Bytes v;
  v(1.0f)(2.0f)(3.0f);
  const auto r = read_ply(header("binary_little_endian", "element nothing 18446744073709551615\n" +
                                 std::string("element vertex 1\nproperty float x\nproperty float y\nproperty float z\n")) + v.s);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
}

TEST(PlyReader, NegativeBinaryListLength) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(std::int8_t{-2});
  const std::string h = header("binary_little_endian", "element vertex 1\nproperty float x\nproperty float y\n"
                                                       "property float z\nproperty list char int n\n");
  const std::string e = error_of(h + b.s);
  EXPECT_HAS(e, "mem.ply: byte " + std::to_string(h.size() + 12));
  EXPECT_HAS(e, "negative list length -2");
}

TEST(PlyReader, ZeroVerticesIsAnEmptyFileError) {
  EXPECT_HAS(error_of(header("ascii", "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n")),
             "mem.ply: the file holds no points");
}

// ---- writer ----

namespace {

Cloud sample_cloud(std::size_t n, bool normals, bool colours, bool fields) {
  Cloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50, 50);
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    if (normals) c.normals.push_back(Vec3f(u(rng), u(rng), u(rng) + 60).normalized());
    if (colours) c.colours.push_back({static_cast<std::uint8_t>(i * 7), static_cast<std::uint8_t>(255 - i),
                                      static_cast<std::uint8_t>(i * 13)});
  }
  if (fields) {
    std::vector<float> a(n), b(n);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = u(rng) * 1e-3f;
      b[i] = static_cast<float>(i);
    }
    c.set_field("intensity", a);
    c.set_field("label", b);
  }
  return c;
}

void expect_same(const Cloud& a, const Cloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.points, b.points);
  ASSERT_EQ(a.normals.size(), b.normals.size());
  for (std::size_t i = 0; i < a.normals.size(); ++i) EXPECT_LT((a.normals[i] - b.normals[i]).norm(), 1e-6f) << i;
  EXPECT_EQ(a.colours, b.colours);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t f = 0; f < a.fields.size(); ++f) {
    EXPECT_EQ(a.fields[f].name, b.fields[f].name);
    EXPECT_EQ(a.fields[f].values, b.fields[f].values);
  }
}

std::string write_ply(const Cloud& cloud, const WriteOptions& options = {}) {
  std::ostringstream out(std::ios::binary);
  write_cloud(out, CloudFormat::ply, cloud, options);
  return out.str();
}

}  // namespace

TEST(PlyWriter, RoundTripBinaryAndAsciiWithEverything) {
  for (bool normals : {false, true})
    for (bool colours : {false, true})
      for (bool fields : {false, true})
        for (bool ascii : {false, true}) {
          SCOPED_TRACE(std::to_string(normals) + std::to_string(colours) + std::to_string(fields) + std::to_string(ascii));
          const Cloud c = sample_cloud(50, normals, colours, fields);
          WriteOptions o;
          o.ascii = ascii;
          const std::string text = write_ply(c, o);
          EXPECT_HAS(text, ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n");
          EXPECT_HAS(text, "comment generated by cloudcurves\n");
          EXPECT_HAS(text, "property float x\n");
          const auto r = read_ply(text);
          EXPECT_EQ(r.report.encoding, ascii ? "ascii" : "binary_little_endian");
          expect_same(c, r.cloud);
        }
}

TEST(PlyWriter, ExactBinaryLayout) {
  Cloud c;
  c.points = {Vec3f(1, 2, 3)};
  c.colours = {{1, 2, 3}};
  c.set_field("k", {0.5f});
  const std::string text = write_ply(c);
  const std::string h =
      "ply\nformat binary_little_endian 1.0\ncomment generated by cloudcurves\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty float k\nend_header\n";
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(std::uint8_t{1})(std::uint8_t{2})(std::uint8_t{3})(0.5f);
  EXPECT_EQ(text, h + b.s);
}

TEST(PlyWriter, AsciiUsesPrecisionSignificantDigits) {
  Cloud c;
  c.points = {Vec3f(1.0f / 3, 2, -1234.5678f)};
  c.normals = {Vec3f(0, 0, 1)};
  c.colours = {{255, 0, 7}};
  c.set_field("f", {0.1f});
  WriteOptions o;
  o.ascii = true;
  o.precision = 4;
  const std::string text = write_ply(c, o);
  EXPECT_HAS(text, "end_header\n0.3333 2 -1235 0 0 1 255 0 7 0.1\n");
  o.precision = 9;
  EXPECT_HAS(write_ply(c, o), "end_header\n0.333333343 2 -1234.56775 0 0 1 255 0 7 0.100000001\n");
}

TEST(PlyWriter, OriginIsWrittenAsDoubleWorldCoordinates) {
  Cloud c;
  c.origin = Vec3d(500000, 4100000, 0);
  c.points = {Vec3f(123.25f, 456.5f, 120), Vec3f(-0.125f, 1.0f / 3, 7)};
  c.normals = {Vec3f(0, 0, 1), Vec3f(1, 0, 0)};
  for (bool ascii : {false, true}) {
    WriteOptions o;
    o.ascii = ascii;
    const std::string text = write_ply(c, o);
    EXPECT_HAS(text, "property double x\nproperty double y\nproperty double z\nproperty float nx\n");
    const auto r = read_ply(text);
    EXPECT_EQ(r.cloud.origin, c.origin);
    EXPECT_EQ(r.cloud.points, c.points);
    EXPECT_EQ(r.cloud.world(0), Vec3d(500123.25, 4100456.5, 120));
  }
  WriteOptions o;
  o.ascii = true;
  EXPECT_HAS(write_ply(c, o), "end_header\n500123.25 4100456.5 120 0 0 1\n");
}

TEST(PlyWriter, EmptyCloudToAStreamIsAValidFile) {
  const std::string text = write_ply(Cloud{});
  EXPECT_EQ(text,
            "ply\nformat binary_little_endian 1.0\ncomment generated by cloudcurves\nelement vertex 0\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_HAS(error_of(text), "mem.ply: the file holds no points");
}

TEST(PlyWriter, FieldNamesAreMadeSafe) {
  Cloud c;
  c.points = {Vec3f(1, 2, 3)};
  c.set_field("my field", {1});
  c.set_field("x", {2});
  c.set_field("red", {3});
  const std::string text = write_ply(c);
  EXPECT_HAS(text, "property float my_field\nproperty float scalar_x\nproperty float scalar_red\n");
  const auto r = read_ply(text);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(r.cloud.field("scalar_x")->values, std::vector<float>{2});
  EXPECT_EQ(r.cloud.field("my_field")->values, std::vector<float>{1});
}

TEST(PlyWriter, RestoresSourceOrderToAFile) {
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(2, 0, 0), Vec3f(0, 0, 0), Vec3f(1, 0, 0)};
  c.input_order = {2, 0, 1};
  const std::string path = dir.path("o.ply");
  write_cloud(path, c);
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.points, (std::vector<Vec3f>{Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0)}));
}

TEST(PlyWriter, MissingFolderThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.path("no/such/folder/out.ply");
  try {
    write_cloud(path, sample_cloud(3, false, false, false));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_HAS(e.what(), path);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(dir.file_count(), 0u);
}

// A write that fails half way (here: the file size limit, as a full disk would) leaves neither a
// partial file nor a temporary, and an existing file keeps its content.
TEST(PlyWriter, FailedWriteLeavesNoPartialFile) {
  TempDir dir;
  const std::string path = dir.path("big.ply");
  std::ofstream(path) << "old";
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_cloud(path, sample_cloud(100000, true, true, true));
  } catch (const Error& e) {
    threw = true;
    EXPECT_HAS(e.what(), path);
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_TRUE(threw);
  EXPECT_EQ(dir.file_count(), 1u);
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "old");
}

TEST(PlyWriter, WritesAndReadsLargeBinaryExactly) {
  TempDir dir;
  const Cloud c = sample_cloud(200000, true, true, true);
  const std::string path = dir.path("large.ply");
  write_cloud(path, c);
  const std::size_t record = 12 + 12 + 3 + 8;
  EXPECT_GT(fs::file_size(path), 200000 * record);
  EXPECT_LT(fs::file_size(path), 200000 * record + 400);
  expect_same(c, read_cloud(path).cloud);
}

TEST(PlyReader, FiniteCoordinatesBeyondFloatRangeAreDropped) {
  Bytes b;
  b(1.0)(2.0)(3.0)(1e300)(0.0)(0.0)(4.0)(5.0)(6.0);
  const std::string data =
      header("binary_little_endian", "element vertex 3\nproperty double x\nproperty double y\nproperty double z\n") + b.s;
  const auto r = read_ply(data);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
  EXPECT_EQ(r.report.dropped_nonfinite, 1u);
  ReadOptions strict;
  strict.strict = true;
  EXPECT_HAS(error_of(data, strict), "beyond float range");
}
