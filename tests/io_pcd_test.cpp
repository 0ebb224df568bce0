// PCD reader and writer: PCL-style fixtures in ascii, binary and binary_compressed (LZF built
// here with lzf_compress) with exact expected values, every malformed-input error with the file
// and line/byte it must name, and round trips.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"
#include <liblzf/lzf.h>

#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

using test::TempDir;

ReadResult read_pcd(const std::string& data, const ReadOptions& options = {}) {
  std::istringstream in(data, std::ios::binary);
  return read_cloud(in, CloudFormat::pcd, "mem.pcd", options);
}

std::string error_of(const std::string& data, const ReadOptions& options = {}) {
  try {
    read_pcd(data, options);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no cloudcurves::Error thrown";
  return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

struct Bytes {
  std::string s;
  template <typename T>
  Bytes& operator()(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));
    return *this;
  }
};

float packed_rgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const std::uint32_t bits = (std::uint32_t{r} << 16) | (std::uint32_t{g} << 8) | b;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// A PCL-style header; `fields` holds the FIELDS/SIZE/TYPE/COUNT lines.
std::string header(const std::string& fields, std::size_t width, std::size_t height, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n" + fields + "WIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data + "\n";
}

const std::string kXyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

}  // namespace

TEST(PcdReader, AsciiExactValues) {
  const auto r = read_pcd(header("FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n", 3, 1, "ascii") +
                          "1 2 3 10\n-1.5 0.25 1e2 20.5\n0 0 -7 0\n");
  ASSERT_EQ(r.cloud.size(), 3u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(r.cloud.points[1], Vec3f(-1.5f, 0.25f, 100));
  EXPECT_EQ(r.cloud.points[2], Vec3f(0, 0, -7));
  ASSERT_NE(r.cloud.field("intensity"), nullptr);
  EXPECT_EQ(r.cloud.field("intensity")->values, (std::vector<float>{10, 20.5f, 0}));
  EXPECT_EQ(r.report.encoding, "ascii");
  EXPECT_EQ(r.report.format, CloudFormat::pcd);
  EXPECT_TRUE(r.report.warnings.empty());
}

// PointXYZRGBNormal with curvature, as PCL writes it, plus every integer type.
TEST(PcdReader, BinaryPclPointTypesAndIntegerTypes) {
  const std::string fields =
      "FIELDS x y z rgb normal_x normal_y normal_z curvature label a b c d e f g\n"
      "SIZE 4 4 4 4 4 4 4 4 4 1 2 8 1 2 8 8\nTYPE F F F F F F F F U I I I U U U F\nCOUNT 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1\n";
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(packed_rgb(255, 128, 1))(0.0f)(0.0f)(2.0f)(0.125f)(std::uint32_t{4000000})(std::int8_t{-5})
      (std::int16_t{-300})(std::int64_t{-123456789})(std::uint8_t{250})(std::uint16_t{65000})(std::uint64_t{1} << 40)(0.5);
  b(-4.0f)(5.5f)(6.0f)(packed_rgb(0, 10, 20))(3.0f)(4.0f)(0.0f)(0.0f)(std::uint32_t{0})(std::int8_t{0})(std::int16_t{0})
      (std::int64_t{0})(std::uint8_t{0})(std::uint16_t{0})(std::uint64_t{0})(-1e300);
  const auto r = read_pcd(header(fields, 2, 1, "binary") + b.s);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.report.encoding, "binary");
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
  EXPECT_EQ(r.cloud.points[1], Vec3f(-4, 5.5f, 6));
  ASSERT_TRUE(r.cloud.has_colours());
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 128, 1}));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{0, 10, 20}));
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(r.cloud.normals[1], Vec3f(0.6f, 0.8f, 0));
  ASSERT_EQ(r.cloud.fields.size(), 9u);
  EXPECT_EQ(r.cloud.field("curvature")->values[0], 0.125f);
  EXPECT_EQ(r.cloud.field("label")->values[0], 4000000);
  EXPECT_EQ(r.cloud.field("a")->values[0], -5);
  EXPECT_EQ(r.cloud.field("b")->values[0], -300);
  EXPECT_EQ(r.cloud.field("c")->values[0], -123456789.0f);
  EXPECT_EQ(r.cloud.field("d")->values[0], 250);
  EXPECT_EQ(r.cloud.field("e")->values[0], 65000);
  EXPECT_EQ(r.cloud.field("f")->values[0], 1099511627776.0f);
  EXPECT_EQ(r.cloud.field("g")->values[0], 0.5f);
  EXPECT_EQ(r.cloud.field("g")->values[1], -std::numeric_limits<float>::infinity());
}

TEST(PcdReader, RgbaIsUnpacked) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(std::uint32_t{0xFF102030});
  const auto r = read_pcd(header("FIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n", 1, 1, "binary") + b.s);
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{0x10, 0x20, 0x30}));
}

TEST(PcdReader, AsciiRgbAsIntegerOrAsFloat) {
  const std::string fields = "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n";
  // Modern PCL prints the packed bits as an integer; old files print the float (here 0x00FF8001
  // is the denormal 2.34483e-38, printed with enough digits to keep its bits).
  const auto r = read_pcd(header(fields, 2, 1, "ascii") + "1 2 3 16744449\n4 5 6 2.3448266e-38\n");
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 128, 1}));
  char text[64];
  std::snprintf(text, sizeof text, "%.9g", packed_rgb(1, 2, 3));
  const auto old = read_pcd(header(fields, 1, 1, "ascii") + "1 2 3 " + text + "\n");
  EXPECT_EQ(old.cloud.colours[0], (Rgb8{1, 2, 3}));
}

TEST(PcdReader, CountAboveOneBecomesNumberedFieldsAndPaddingIsSkipped) {
  const std::string fields = "FIELDS x y z _ sig\nSIZE 4 4 4 1 4\nTYPE F F F U F\nCOUNT 1 1 1 4 3\n";
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(std::uint32_t{0xFFFFFFFF})(0.5f)(1.5f)(2.5f);
  const auto r = read_pcd(header(fields, 1, 1, "binary") + b.s);
  ASSERT_EQ(r.cloud.fields.size(), 3u);
  EXPECT_EQ(r.cloud.fields[0].name, "sig_0");
  EXPECT_EQ(r.cloud.fields[2].name, "sig_2");
  EXPECT_EQ(r.cloud.field("sig_1")->values, std::vector<float>{1.5f});
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, 2, 3));
  const auto a = read_pcd(header(fields, 1, 1, "ascii") + "1 2 3 0 0 0 0 7 8 9\n");
  EXPECT_EQ(a.cloud.field("sig_2")->values, std::vector<float>{9});
}

TEST(PcdReader, BinaryCompressedIsFieldMajorLzf) {
  const std::string fields = "FIELDS x y z rgb intensity\nSIZE 4 4 4 4 1\nTYPE F F F F U\nCOUNT 1 1 1 1 1\n";
  Bytes raw;
  const float x[] = {1, 2, 3}, y[] = {-1, -2, -3}, z[] = {0.5f, 0.25f, 0.125f};
  for (float v : x) raw(v);
  for (float v : y) raw(v);
  for (float v : z) raw(v);
  raw(packed_rgb(1, 2, 3))(packed_rgb(4, 5, 6))(packed_rgb(7, 8, 9));
  raw(std::uint8_t{10})(std::uint8_t{20})(std::uint8_t{30});
  std::vector<char> packed(raw.s.size() * 2 + 64);
  const unsigned int c = lzf_compress(raw.s.data(), static_cast<unsigned>(raw.s.size()), packed.data(),
                                      static_cast<unsigned>(packed.size()));
  ASSERT_GT(c, 0u);
  Bytes sizes;
  sizes(std::uint32_t{c})(static_cast<std::uint32_t>(raw.s.size()));
  const auto r = read_pcd(header(fields, 3, 1, "binary_compressed") + sizes.s + std::string(packed.data(), c));
  EXPECT_EQ(r.report.encoding, "binary_compressed");
  ASSERT_EQ(r.cloud.size(), 3u);
  EXPECT_EQ(r.cloud.points[0], Vec3f(1, -1, 0.5f));
  EXPECT_EQ(r.cloud.points[2], Vec3f(3, -3, 0.125f));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{4, 5, 6}));
  EXPECT_EQ(r.cloud.field("intensity")->values, (std::vector<float>{10, 20, 30}));
}

TEST(PcdReader, BinaryCompressedLargeRepetitiveCloud) {
  // 100000 identical points compress about 88 times: the ratio bound must still accept them.
  Bytes raw;
  for (int axis = 0; axis < 3; ++axis)
    for (int i = 0; i < 100000; ++i) raw(static_cast<float>(axis));
  std::vector<char> packed(raw.s.size() + 1024);
  const unsigned int c = lzf_compress(raw.s.data(), static_cast<unsigned>(raw.s.size()), packed.data(),
                                      static_cast<unsigned>(packed.size()));
  ASSERT_GT(c, 0u);
  EXPECT_LT(c, raw.s.size() / 50);
  Bytes sizes;
  sizes(std::uint32_t{c})(static_cast<std::uint32_t>(raw.s.size()));
  const auto r = read_pcd(header(kXyz, 100000, 1, "binary_compressed") + sizes.s + std::string(packed.data(), c));
  ASSERT_EQ(r.cloud.size(), 100000u);
  EXPECT_EQ(r.cloud.points[99999], Vec3f(0, 1, 2));
}

TEST(PcdReader, OrganizedCloudDropsNaNPoints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(nan)(nan)(nan)(4.0f)(5.0f)(6.0f)(nan)(nan)(nan)(7.0f)(8.0f)(9.0f)(10.0f)(11.0f)(12.0f);
  const std::string data = header(kXyz, 3, 2, "binary") + b.s;
  const auto r = read_pcd(data);
  ASSERT_EQ(r.cloud.size(), 4u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
  EXPECT_EQ(r.cloud.points[3], Vec3f(10, 11, 12));
  EXPECT_EQ(r.report.dropped_nonfinite, 2u);
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_HAS(r.report.warnings[0], "mem.pcd");
  ReadOptions strict;
  strict.strict = true;
  EXPECT_HAS(error_of(data, strict), "mem.pcd: byte " + std::to_string(header(kXyz, 3, 2, "binary").size() + 12));
  const std::string text = header(kXyz, 2, 1, "ascii") + "1 2 3\nnan nan nan\n";
  EXPECT_EQ(read_pcd(text).report.dropped_nonfinite, 1u);
  EXPECT_HAS(error_of(text, strict), "mem.pcd: line 13");
}

TEST(PcdReader, HeaderWithoutTypeCountOrPointsAndCrLf) {
  const auto r = read_pcd("VERSION .5\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nWIDTH 2\r\nHEIGHT 1\r\nDATA ascii\r\n1 2 3\r\n4 5 6\r\n");
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.points[1], Vec3f(4, 5, 6));
}

TEST(PcdReader, ReadsFromAFile) {
  TempDir dir;
  const std::string path = dir.path("scan.pcd");
  std::ofstream(path, std::ios::binary) << header(kXyz, 1, 1, "ascii") << "7 8 9\n";
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.points[0], Vec3f(7, 8, 9));
  EXPECT_EQ(r.report.format, CloudFormat::pcd);
}

// ---- malformed input ----

TEST(PcdReader, PointsIsNotWidthTimesHeight) {
  const std::string h = "VERSION 0.7\n" + kXyz + "WIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n";
  EXPECT_HAS(error_of(h), "mem.pcd: line 8: POINTS 5 is not WIDTH * HEIGHT = 3 * 2");
}

TEST(PcdReader, TruncatedBinary) {
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(4.0f);
  const std::string h = header(kXyz, 2, 1, "binary");
  const std::string e = error_of(h + b.s);
  EXPECT_HAS(e, "mem.pcd: byte " + std::to_string(h.size()));
  EXPECT_HAS(e, "2 points of 12 bytes");
}

TEST(PcdReader, TruncatedAscii) {
  EXPECT_HAS(error_of(header(kXyz, 3, 1, "ascii") + "1 2 3\n4 5 6\n"),
             "mem.pcd: line 14: file ends after 2 of the 3 points");
}

TEST(PcdReader, NonNumericAndTooFewValues) {
  EXPECT_HAS(error_of(header(kXyz, 2, 1, "ascii") + "1 2 3\n4 x 6\n"), "mem.pcd: line 13: 'x' is not a number (field 'y')");
  EXPECT_HAS(error_of(header(kXyz, 2, 1, "ascii") + "1 2 3\n4 5\n"), "mem.pcd: line 13: too few values: 2 of the 3");
}

TEST(PcdReader, BadSizesTypesAndCounts) {
  auto with = [](const std::string& fields) { return error_of("VERSION 0.7\n" + fields + "WIDTH 1\nDATA ascii\n1 2 3\n"); };
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 3\n"), "mem.pcd: line 3: SIZE '3' of field 'z' is not 1, 2, 4 or 8");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4\n"), "mem.pcd: line 3: SIZE has 2 entries for 3 fields");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 4\nTYPE F F D\n"), "mem.pcd: line 4: TYPE 'D' of field 'z'");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\n"), "TYPE F with SIZE 2");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\n"), "mem.pcd: line 5: COUNT '0' of field 'y'");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 99999999\n"), "mem.pcd: line 5");
  EXPECT_HAS(with("FIELDS x y x\nSIZE 4 4 4\n"), "mem.pcd: line 2: field 'x' declared twice");
  EXPECT_HAS(with("FIELDS x y\nSIZE 4 4\n"), "mem.pcd: line 2: no field 'z'");
  EXPECT_HAS(with("SIZE 4 4 4\n"), "mem.pcd: line 2: SIZE before FIELDS");
  EXPECT_HAS(with("FIELDS x y z\nSIZE 4 4 4\nWIDTH 2\n"), "mem.pcd: line 5: WIDTH given twice (first on line 4)");
}

TEST(PcdReader, UnknownKeyMissingDataUnknownData) {
  EXPECT_HAS(error_of("ply\nformat ascii 1.0\n"), "mem.pcd: line 1: unknown header key 'ply'");
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH 1\n"), "mem.pcd: line 6: file ends before the DATA line");
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH 1\nDATA binary_lz4\n"), "mem.pcd: line 7: unknown DATA 'binary_lz4'");
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH -1\nDATA ascii\n"), "mem.pcd: line 6: WIDTH '-1'");
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH 1\nVIEWPOINT 0 0 0 1\nDATA ascii\n"), "mem.pcd: line 7: VIEWPOINT");
  EXPECT_HAS(error_of(""), "mem.pcd: line 1: file ends before the DATA line");
}

TEST(PcdReader, CompressedSizesThatLie) {
  const std::string h = header(kXyz, 1, 1, "binary_compressed");
  Bytes beyond;
  beyond(std::uint32_t{1000})(std::uint32_t{12})(std::uint32_t{0});
  EXPECT_HAS(error_of(h + beyond.s), "mem.pcd: byte " + std::to_string(h.size()) + ": compressed size 1000 reaches beyond");
  Bytes wrong_raw;
  wrong_raw(std::uint32_t{2})(std::uint32_t{4000000000u})(std::uint16_t{0});
  EXPECT_HAS(error_of(h + wrong_raw.s), "mem.pcd: byte " + std::to_string(h.size() + 4) + ": uncompressed size 4000000000");
  const std::string big = header(kXyz, 100000, 1, "binary_compressed");
  Bytes ratio;
  ratio(std::uint32_t{2})(std::uint32_t{1200000})(std::uint16_t{0});
  EXPECT_HAS(error_of(big + ratio.s), "cannot hold 1200000 bytes");
  EXPECT_HAS(error_of(h + std::string("\x05\x00", 2)), "mem.pcd: byte " + std::to_string(h.size() + 2) + ": file ends inside the binary_compressed sizes");
}

TEST(PcdReader, CorruptLzfData) {
  const std::string h = header(kXyz, 1, 1, "binary_compressed");
  Bytes bad;  // a back reference before the start of the output
  bad(std::uint32_t{2})(std::uint32_t{12})(std::uint8_t{0x20})(std::uint8_t{0x05});
  EXPECT_HAS(error_of(h + bad.s), "mem.pcd: byte " + std::to_string(h.size() + 8) + ": LZF decompression failed");
  Bytes short_data;  // one literal byte where 12 are due
  short_data(std::uint32_t{2})(std::uint32_t{12})(std::uint8_t{0x00})(std::uint8_t{0x41});
  EXPECT_HAS(error_of(h + short_data.s), "LZF decompression failed");
}

TEST(PcdReader, AbsurdPointCountsFailWithoutAllocating) {
  const std::string h = "VERSION 0.7\n" + kXyz + "WIDTH 4000000000\nHEIGHT 4000000000\nDATA binary\n";
  EXPECT_HAS(error_of(h + "abc"), "mem.pcd: byte " + std::to_string(h.size()));
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH 999999999999\nHEIGHT 1\nDATA ascii\n1 2 3\n"),
             "mem.pcd: line 10: file ends after 1 of the 999999999999 points");
  EXPECT_HAS(error_of("VERSION 0.7\n" + kXyz + "WIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 0\nDATA ascii\n"),
             "mem.pcd: line 7: WIDTH * HEIGHT = 4294967296 * 4294967296 overflows 64 bits");
}

// ---- writer ----

namespace {

Cloud sample_cloud(std::size_t n, bool normals, bool colours, bool fields) {
  Cloud c;
  std::mt19937 rng(11);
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
    c.set_field("curvature", b);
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

std::string write_pcd(const Cloud& cloud, const WriteOptions& options = {}) {
  std::ostringstream out(std::ios::binary);
  write_cloud(out, CloudFormat::pcd, cloud, options);
  return out.str();
}

}  // namespace

TEST(PcdWriter, RoundTripBinaryAndAsciiWithEverything) {
  for (bool normals : {false, true})
    for (bool colours : {false, true})
      for (bool fields : {false, true})
        for (bool ascii : {false, true}) {
          SCOPED_TRACE(std::to_string(normals) + std::to_string(colours) + std::to_string(fields) + std::to_string(ascii));
          const Cloud c = sample_cloud(40, normals, colours, fields);
          WriteOptions o;
          o.ascii = ascii;
          const std::string text = write_pcd(c, o);
          EXPECT_HAS(text, ascii ? "\nDATA ascii\n" : "\nDATA binary\n");
          const auto r = read_pcd(text);
          EXPECT_EQ(r.report.encoding, ascii ? "ascii" : "binary");
          expect_same(c, r.cloud);
        }
}

TEST(PcdWriter, ExactHeaderAndBinaryLayout) {
  Cloud c;
  c.points = {Vec3f(1, 2, 3)};
  c.normals = {Vec3f(0, 0, 1)};
  c.colours = {{255, 128, 1}};
  c.set_field("intensity", {0.5f});
  const std::string text = write_pcd(c);
  const std::string h =
      "# .PCD v0.7 - Point Cloud Data file format\n# generated by cloudcurves\nVERSION 0.7\n"
      "FIELDS x y z normal_x normal_y normal_z rgb intensity\nSIZE 4 4 4 4 4 4 4 4\nTYPE F F F F F F U F\n"
      "COUNT 1 1 1 1 1 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n";
  // rgb as PCL 1.13 writes it: U 4 holding 0xAARRGGBB with opaque alpha. As TYPE F, the ascii
  // integer read as a float gave PCL and Open3D wrong colours.
  Bytes b;
  b(1.0f)(2.0f)(3.0f)(0.0f)(0.0f)(1.0f)(std::uint32_t{0xffff8001})(0.5f);
  EXPECT_EQ(text, h + b.s);
  WriteOptions o;
  o.ascii = true;
  const std::string ascii = write_pcd(c, o);
  EXPECT_HAS(ascii, "TYPE F F F F F F U F\n");
  EXPECT_HAS(ascii, "DATA ascii\n1 2 3 0 0 1 4294934529 0.5\n");
}

TEST(PcdWriter, OriginIsWrittenAsF8WorldCoordinates) {
  Cloud c;
  c.origin = Vec3d(500000, 4100000, 0);
  c.points = {Vec3f(123.25f, 456.5f, 120), Vec3f(-0.125f, 1.0f / 3, 7)};
  for (bool ascii : {false, true}) {
    WriteOptions o;
    o.ascii = ascii;
    const std::string text = write_pcd(c, o);
    EXPECT_HAS(text, "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\n");
    // Open3D 0.16 reads binary F 8 as zeros: such a file is always ascii, and the report says so.
    EXPECT_HAS(text, "DATA ascii\n");
    const auto r = read_pcd(text);
    EXPECT_EQ(r.cloud.origin, c.origin);
    EXPECT_EQ(r.cloud.points, c.points);
  }
  std::ostringstream out;
  const WriteReport report = write_cloud(out, CloudFormat::pcd, c);
  EXPECT_EQ(report.encoding, "ascii");
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_HAS(report.warnings[0], "Open3D 0.16 reads as zeros from binary PCD");
  WriteOptions o;
  o.ascii = true;
  EXPECT_HAS(write_pcd(c, o), "DATA ascii\n500123.25 4100456.5 120\n");
}

TEST(PcdWriter, EmptyCloudToAStreamIsAValidFile) {
  const std::string text = write_pcd(Cloud{});
  EXPECT_HAS(text, "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA binary\n");
  EXPECT_EQ(text.back(), '\n');
  EXPECT_HAS(error_of(text), "mem.pcd: the file holds no points");
}

TEST(PcdWriter, FieldNamesAreMadeSafe) {
  Cloud c;
  c.points = {Vec3f(1, 2, 3)};
  c.set_field("range m", {1});
  c.set_field("rgb", {2});
  c.set_field("_", {3});
  const std::string text = write_pcd(c);
  EXPECT_HAS(text, "FIELDS x y z range_m scalar_rgb scalar__\n");
  const auto r = read_pcd(text);
  EXPECT_EQ(r.cloud.field("scalar_rgb")->values, std::vector<float>{2});
  EXPECT_EQ(r.cloud.field("scalar__")->values, std::vector<float>{3});
}

TEST(PcdWriter, MissingFolderThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.path("missing/out.pcd");
  try {
    write_cloud(path, sample_cloud(3, false, false, false));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_HAS(e.what(), path);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(dir.file_count(), 0u);
}

TEST(PcdWriter, FailedWriteLeavesNoPartialFile) {
  TempDir dir;
  const std::string path = dir.path("big.pcd");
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
  EXPECT_EQ(dir.file_count(), 0u);
}

TEST(PcdWriter, LargeFileRoundTrip) {
  TempDir dir;
  const Cloud c = sample_cloud(150000, true, true, true);
  const std::string path = dir.path("large.pcd");
  write_cloud(path, c);
  expect_same(c, read_cloud(path).cloud);
  WriteOptions o;
  o.ascii = true;
  write_cloud(path, c, o);
  expect_same(c, read_cloud(path).cloud);
}
