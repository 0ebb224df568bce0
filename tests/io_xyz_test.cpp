// The XYZ family reader and writer: hand-written files as CloudCompare, Leica, spreadsheets and
// scanners write them, the column rules, the errors, and round trips.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <streambuf>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

using test::TempDir;

using test::read_text;

// The message of the cloudcurves::Error that `f` throws; a test failure if it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no cloudcurves::Error thrown";
  return {};
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

void expect_point(const Cloud& c, std::size_t i, double x, double y, double z) {
  ASSERT_LT(i, c.size());
  EXPECT_EQ(c.world(i).x(), x) << "point " << i;
  EXPECT_EQ(c.world(i).y(), y) << "point " << i;
  EXPECT_EQ(c.world(i).z(), z) << "point " << i;
}

std::vector<std::string> field_names(const Cloud& c) {
  std::vector<std::string> names;
  for (const auto& f : c.fields) names.push_back(f.name);
  return names;
}

}  // namespace

TEST(XyzRead, ThreeColumns) {
  TempDir dir;
  const auto r = read_cloud(dir.write("a.xyz", "1 2 3\n-4.5 5e-1 +6\n\t7   8\t9  \n"));
  ASSERT_EQ(r.cloud.size(), 3u);
  expect_point(r.cloud, 0, 1, 2, 3);
  expect_point(r.cloud, 1, -4.5, 0.5, 6);
  expect_point(r.cloud, 2, 7, 8, 9);
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_FALSE(r.cloud.has_colours());
  EXPECT_TRUE(r.cloud.fields.empty());
  EXPECT_EQ(r.report.format, CloudFormat::xyz);
  EXPECT_EQ(r.report.encoding, "ascii");
  EXPECT_TRUE(r.report.warnings.empty());
  EXPECT_EQ(r.report.bytes, read_text(dir.path("a.xyz")).size());
}

TEST(XyzRead, CloudCompareHeaderWithColours) {
  TempDir dir;
  const auto r = read_cloud(dir.write("cc.txt", "//X Y Z R G B\n1.5 2.5 3.5 255 128 0\n4 5 6 1 2 3\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 0, 1.5, 2.5, 3.5);
  ASSERT_TRUE(r.cloud.has_colours());
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 128, 0}));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{1, 2, 3}));
  EXPECT_TRUE(r.cloud.fields.empty());
}

TEST(XyzRead, CloudCompareCommaHeaderWithNormalsAndScalar) {
  TempDir dir;
  const auto r = read_cloud(dir.write(
      "cc.txt", "//X,Y,Z,R,G,B,Nx,Ny,Nz,Intensity\n1,2,3,10,20,30,0,0,2,0.25\n4,5,6,0,0,0,3,0,0,7\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{10, 20, 30}));
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 0, 1));  // normalised
  EXPECT_EQ(r.cloud.normals[1], Vec3f(1, 0, 0));
  ASSERT_EQ(field_names(r.cloud), std::vector<std::string>{"Intensity"});
  EXPECT_EQ(r.cloud.fields[0].values, (std::vector<float>{0.25f, 7.0f}));
}

TEST(XyzRead, CloudCompareFloatColours) {
  TempDir dir;
  const auto r = read_cloud(dir.write("cc.asc", "//X Y Z Rf Gf Bf\n0 0 0 1 0.5 0\n"));
  ASSERT_TRUE(r.cloud.has_colours());
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{255, 128, 0}));
}

TEST(XyzRead, PlainHeaderOfNames) {
  TempDir dir;
  const auto r = read_cloud(dir.write("h.xyz",
                                      "x y z nx ny nz red green blue intensity\n"
                                      "1 2 3 0 1 0 9 8 7 100\n"));
  ASSERT_EQ(r.cloud.size(), 1u);
  expect_point(r.cloud, 0, 1, 2, 3);
  EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 1, 0));
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{9, 8, 7}));
  ASSERT_EQ(field_names(r.cloud), std::vector<std::string>{"intensity"});
  EXPECT_EQ(r.cloud.fields[0].values[0], 100.0f);
}

TEST(XyzRead, HeaderNamesAreCaseInsensitiveAndAnyOrder) {
  TempDir dir;
  const auto r = read_cloud(dir.write("h.txt", "Intensity Z normal_x Y normal_y X normal_z\n5 3 1 2 0 1 0\n"));
  expect_point(r.cloud, 0, 1, 2, 3);
  EXPECT_EQ(r.cloud.normals[0], Vec3f(1, 0, 0));
  EXPECT_EQ(r.cloud.fields[0].name, "Intensity");
  EXPECT_EQ(r.cloud.fields[0].values[0], 5.0f);
}

TEST(XyzRead, CsvWithHeader) {
  TempDir dir;
  const auto r = read_cloud(dir.write("s.csv", "X,Y,Z,Intensity\n1.25, 2 ,3,10\n4,5,6,11\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 0, 1.25, 2, 3);
  ASSERT_EQ(field_names(r.cloud), std::vector<std::string>{"Intensity"});
  EXPECT_EQ(r.cloud.fields[0].values, (std::vector<float>{10, 11}));
}

TEST(XyzRead, CsvQuotedHeaderAndTrailingComma) {
  TempDir dir;
  const auto r = read_cloud(dir.write("q.csv", "\"x\",\"y\",\"z\",\"class\",\n1,2,3,4,\n5,6,7,8,\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 5, 6, 7);
  ASSERT_EQ(field_names(r.cloud), std::vector<std::string>{"class"});
  EXPECT_EQ(r.cloud.fields[0].values[1], 8.0f);
}

TEST(XyzRead, CommasInATxtFile) {
  TempDir dir;
  const auto r = read_cloud(dir.write("c.txt", "1,2,3\n4,5,6\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
}

TEST(XyzRead, Semicolons) {
  TempDir dir;
  const auto r = read_cloud(dir.write("s.txt", "x;y;z;i\n1;2;3;4\n5.5 ; 6 ; 7 ; 8\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 5.5, 6, 7);
  EXPECT_EQ(r.cloud.fields[0].values[1], 8.0f);
}

TEST(XyzRead, CommentsAndBlankLinesAnywhere) {
  TempDir dir;
  const auto r = read_cloud(dir.write("c.xyz",
                                      "# exported by a scanner\n% matlab comment\n// another\n\n   \n"
                                      "1 2 3\n# in the middle\n\n  // indented comment\n4 5 6\n\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
  EXPECT_TRUE(r.cloud.fields.empty());
}

TEST(XyzRead, ProseCommentsAreNotHeaders) {
  TempDir dir;
  const auto r = read_cloud(dir.write("p.xyz", "# columns: x y z then intensity\n# X Y Z in metres\n1 2 3 4\n"));
  expect_point(r.cloud, 0, 1, 2, 3);
  EXPECT_EQ(r.cloud.fields[0].name, "scalar4");  // the second comment named only x y z
  EXPECT_TRUE(r.report.warnings.size() == 1u && r.report.warnings[0].find("line 2") != std::string::npos);
}

TEST(XyzRead, CrlfLineEnds) {
  TempDir dir;
  const auto r = read_cloud(dir.write("w.txt", "//X,Y,Z,R,G,B\r\n1,2,3,4,5,6\r\n7,8,9,10,11,12\r\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 7, 8, 9);
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{10, 11, 12}));
}

TEST(XyzRead, ByteOrderMarkAndNoFinalNewline) {
  TempDir dir;
  const auto r = read_cloud(dir.write("bom.csv", "\xEF\xBB\xBFX,Y,Z\n1,2,3\n4,5,6"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
}

TEST(XyzRead, ClassicMacLineEnds) {
  TempDir dir;
  const auto r = read_cloud(dir.write("mac.xyz", "x y z\r1 2 3\r4 5 6\r"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
}

TEST(XyzError, Utf16IsNamed) {
  TempDir dir;
  const std::string path = dir.write("u.txt", std::string("\xFF\xFEx\0 \0y\0 \0z\0\n\0", 14));
  EXPECT_CONTAINS(error_of([&] { read_cloud(path); }), path + ": line 1: UTF-16");
}

TEST(XyzRead, PtsCountLineAndIntensity) {
  TempDir dir;
  const auto r = read_cloud(dir.write("scan.pts", "3\n1 2 3 -100\n4 5 6 200\n7 8 9 0\n"));
  ASSERT_EQ(r.cloud.size(), 3u);
  expect_point(r.cloud, 2, 7, 8, 9);
  ASSERT_EQ(field_names(r.cloud), std::vector<std::string>{"intensity"});
  EXPECT_EQ(r.cloud.fields[0].values, (std::vector<float>{-100, 200, 0}));
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(XyzRead, PtsSevenColumns) {
  TempDir dir;
  const auto r = read_cloud(dir.write("scan.pts", "2\n1 2 3 -5 10 20 30\n4 5 6 7 255 0 1\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.fields[0].name, "intensity");
  EXPECT_EQ(r.cloud.fields[0].values, (std::vector<float>{-5, 7}));
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{10, 20, 30}));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{255, 0, 1}));
}

TEST(XyzRead, PtsCountThatLiesIsAWarning) {
  TempDir dir;
  const std::string path = dir.write("lie.pts", "5\n1 2 3 4\n5 6 7 8\n");
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.size(), 2u);
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_CONTAINS(r.report.warnings[0], path);
  EXPECT_CONTAINS(r.report.warnings[0], "announces 5 points");
  EXPECT_CONTAINS(r.report.warnings[0], "holds 2");
}

TEST(XyzRead, PtsConcatenatedSections) {
  TempDir dir;
  const auto r = read_cloud(dir.write("cat.pts", "2\n1 2 3 4\n5 6 7 8\n1\n9 10 11 12\n"));
  ASSERT_EQ(r.cloud.size(), 3u);
  expect_point(r.cloud, 2, 9, 10, 11);
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(XyzRead, SixIntegerColumnsWithoutHeaderAreColours) {
  TempDir dir;
  const auto r = read_cloud(dir.write("c.xyz", "0.5 1.5 2.5 0 128 255\n1 1 1 1.5 300 -2\n"));
  ASSERT_TRUE(r.cloud.has_colours());  // decided by the first data line
  EXPECT_EQ(r.cloud.colours[0], (Rgb8{0, 128, 255}));
  EXPECT_EQ(r.cloud.colours[1], (Rgb8{2, 255, 0}));  // clamped
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_TRUE(r.cloud.fields.empty());
}

TEST(XyzRead, SixColumnsThatAreNotByteIntegersAreFields) {
  TempDir dir;
  for (const char* line : {"1 2 3 0.5 0.5 0.7\n", "1 2 3 10 20 256\n", "1 2 3 0.0 0 1\n", "1 2 3 -1 2 3\n"}) {
    const auto r = read_cloud(dir.write("f.xyz", line));
    EXPECT_FALSE(r.cloud.has_colours()) << line;
    EXPECT_FALSE(r.cloud.has_normals()) << line;
    EXPECT_EQ(field_names(r.cloud), (std::vector<std::string>{"scalar4", "scalar5", "scalar6"})) << line;
  }
  const auto r = read_cloud(dir.write("f.xyz", "1 2 3 0.5 20 256\n"));
  EXPECT_EQ(r.cloud.fields[0].values[0], 0.5f);
  EXPECT_EQ(r.cloud.fields[2].values[0], 256.0f);
}

TEST(XyzRead, ExtraColumnsWithoutHeaderAreScalarFields) {
  TempDir dir;
  const auto r = read_cloud(dir.write("e.xyz", "1 2 3 4.5 -6\n"));
  EXPECT_EQ(field_names(r.cloud), (std::vector<std::string>{"scalar4", "scalar5"}));
  EXPECT_EQ(r.cloud.fields[1].values[0], -6.0f);
  const auto nine = read_cloud(dir.write("n.xyz", "1 2 3 10 20 30 0.5 0.25 7\n"));
  EXPECT_EQ(nine.cloud.colours[0], (Rgb8{10, 20, 30}));
  EXPECT_EQ(field_names(nine.cloud), (std::vector<std::string>{"scalar7", "scalar8", "scalar9"}));
}

TEST(XyzRead, NormalsOption) {
  TempDir dir;
  const std::string path = dir.write("n.xyz", "1 2 3 0 0 2\n4 5 6 0 3 0\n");
  const auto plain = read_cloud(path);  // integers 0..255: colours without the option
  EXPECT_TRUE(plain.cloud.has_colours());
  EXPECT_FALSE(plain.cloud.has_normals());
  ReadOptions with;
  with.xyz_normals = true;
  const auto r = read_cloud(path, with);
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_FALSE(r.cloud.has_colours());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(r.cloud.normals[1], Vec3f(0, 1, 0));
  // Normals and then colours.
  const auto nine = read_cloud(dir.write("n9.xyz", "1 2 3 0.6 0 0.8 1 2 3\n"), with);
  EXPECT_NEAR(nine.cloud.normals[0].x(), 0.6f, 1e-7);
  EXPECT_EQ(nine.cloud.colours[0], (Rgb8{1, 2, 3}));
  // Too few columns for normals.
  const std::string four = dir.write("four.xyz", "1 2 3 4\n");
  const std::string msg = error_of([&] { read_cloud(four, with); });
  EXPECT_CONTAINS(msg, four + ": line 1:");
  EXPECT_CONTAINS(msg, "normals");
}

TEST(XyzRead, NormalsOptionAgainstTheHeader) {
  TempDir dir;
  const std::string path = dir.write("h.xyz", "x y z nx ny nz\n1 2 3 0 0 1\n");
  ReadOptions off;
  off.xyz_normals = false;
  const auto r = read_cloud(path, off);
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_EQ(field_names(r.cloud), (std::vector<std::string>{"nx", "ny", "nz"}));
  ReadOptions on;
  on.xyz_normals = true;
  const auto forced = read_cloud(dir.write("i.xyz", "x y z a b c\n1 2 3 0 0 5\n"), on);
  ASSERT_TRUE(forced.cloud.has_normals());
  EXPECT_EQ(forced.cloud.normals[0], Vec3f(0, 0, 1));
}

TEST(XyzRead, HeaderShorterThanDataWarns) {
  TempDir dir;
  const std::string path = dir.write("s.xyz", "x y z\n1 2 3 4\n");
  const auto r = read_cloud(path);
  EXPECT_EQ(field_names(r.cloud), std::vector<std::string>{"scalar4"});
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_CONTAINS(r.report.warnings[0], path);
}

TEST(XyzRead, NanAndInfTokensAreDroppedOrRefused) {
  TempDir dir;
  const std::string path = dir.write("nan.xyz", "1 2 3\nnan 0 0\n4 inf 6\n7 8 -INF\n9 9 9\nNaN 1 1\n");
  const auto r = read_cloud(path);
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 9, 9, 9);
  EXPECT_EQ(r.report.dropped_nonfinite, 4u);
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_CONTAINS(r.report.warnings[0], path);
  ReadOptions strict;
  strict.strict = true;
  const std::string msg = error_of([&] { read_cloud(path, strict); });
  EXPECT_CONTAINS(msg, path + ": line 2");
}

TEST(XyzRead, NanInAFieldIsKept) {
  TempDir dir;
  const auto r = read_cloud(dir.write("f.xyz", "x y z k\n1 2 3 nan\n"));
  ASSERT_EQ(r.cloud.size(), 1u);
  EXPECT_TRUE(std::isnan(r.cloud.fields[0].values[0]));
}

TEST(XyzRead, GlobalShiftForGeoreferencedCoordinates) {
  TempDir dir;
  const auto r = read_cloud(dir.write("geo.xyz", "512345.125 5412345.5 312.25\n512346.375 5412346.75 313\n"));
  EXPECT_EQ(r.cloud.origin, Vec3d(512000, 5412000, 0));
  expect_point(r.cloud, 0, 512345.125, 5412345.5, 312.25);
  expect_point(r.cloud, 1, 512346.375, 5412346.75, 313);
}

TEST(XyzError, FewerColumnsNamesFileAndLine) {
  TempDir dir;
  const std::string path = dir.write("bad.xyz", "# c\n1 2 3\n4 5 6\n7 8\n");
  const std::string msg = error_of([&] { read_cloud(path); });
  EXPECT_CONTAINS(msg, path + ": line 4:");
  EXPECT_CONTAINS(msg, "2 columns");
  EXPECT_CONTAINS(msg, "line 2");
}

TEST(XyzError, MoreColumnsNamesFileAndLine) {
  TempDir dir;
  const std::string path = dir.write("bad.xyz", "1 2 3\n4 5 6 7\n");
  const std::string msg = error_of([&] { read_cloud(path); });
  EXPECT_CONTAINS(msg, path + ": line 2:");
  EXPECT_CONTAINS(msg, "4 columns");
}

TEST(XyzError, NonNumericTokenIsNamed) {
  TempDir dir;
  const std::string path = dir.write("bad.xyz", "1 2 3\n4 5x 6\n");
  const std::string msg = error_of([&] { read_cloud(path); });
  EXPECT_CONTAINS(msg, path + ": line 2:");
  EXPECT_CONTAINS(msg, "'5x'");
  const std::string csv = dir.write("bad.csv", "x,y,z\n1,2,3\n4,,6\n");
  const std::string empty = error_of([&] { read_cloud(csv); });
  EXPECT_CONTAINS(empty, csv + ": line 3:");
  EXPECT_CONTAINS(empty, "column 2 is empty");
  const std::string first = dir.write("first.xyz", "1 2 abc\n");
  EXPECT_CONTAINS(error_of([&] { read_cloud(first); }), first + ": line 1: 'abc'");
  const std::string decimal = dir.write("dec.csv", "1,5;2,5;3,5\n");
  EXPECT_CONTAINS(error_of([&] { read_cloud(decimal); }), "decimal commas");
}

TEST(XyzError, TooFewColumnsAndHeadersWithoutCoordinates) {
  TempDir dir;
  const std::string two = dir.write("two.xyz", "1 2\n");
  EXPECT_CONTAINS(error_of([&] { read_cloud(two); }), two + ": line 1:");
  const std::string names = dir.write("names.xyz", "# c\na b c\n1 2 3\n");
  const std::string msg = error_of([&] { read_cloud(names); });
  EXPECT_CONTAINS(msg, names + ": line 2:");
  EXPECT_CONTAINS(msg, "x, y and z");
  const std::string twice = dir.write("twice.xyz", "x y z x\n1 2 3 4\n");
  EXPECT_CONTAINS(error_of([&] { read_cloud(twice); }), twice + ": line 1: columns 1 and 4");
  const std::string text = dir.write("text.xyz", "1 2 3\nx y z\n");
  EXPECT_CONTAINS(error_of([&] { read_cloud(text); }), text + ": line 2: 'x'");
}

TEST(XyzError, EmptyAndCommentOnlyFiles) {
  TempDir dir;
  for (const char* content : {"", "\n\n", "# only a comment\n", "//X Y Z\n", "3\n"}) {
    const std::string path = dir.write("e.xyz", content);
    EXPECT_CONTAINS(error_of([&] { read_cloud(path); }), path + ":");
  }
  EXPECT_CONTAINS(error_of([&] { read_cloud(dir.path("missing.xyz")); }), "missing.xyz: no such file");
}

TEST(XyzRead, FromAStreamAndWithoutSeeking) {
  // A stream that cannot seek (a pipe): reading works, progress is skipped.
  struct Pipe : std::streambuf {
    explicit Pipe(std::string s) : data(std::move(s)) { setg(data.data(), data.data(), data.data() + data.size()); }
    pos_type seekoff(off_type, std::ios_base::seekdir, std::ios_base::openmode) override { return pos_type(-1); }
    std::string data;
  } pipe("1 2 3\n4 5 6\n");
  std::istream in(&pipe);
  ReadOptions options;
  int calls = 0;
  options.progress = [&](std::string_view, double) { ++calls; };
  const auto r = read_cloud(in, CloudFormat::xyz, "pipe", options);
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 1, 4, 5, 6);
  EXPECT_EQ(calls, 0);
}

TEST(XyzRead, ProgressReportsRiseToOne) {
  std::string text;
  for (int i = 0; i < 600000; ++i) text += std::to_string(i) + ".125 -2.5 " + std::to_string(i % 1000) + "\n";
  ASSERT_GT(text.size(), 8u << 20);
  std::istringstream in(text);
  std::vector<double> fractions;
  ReadOptions options;
  options.progress = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "read");
    fractions.push_back(f);
  };
  const auto r = read_cloud(in, CloudFormat::xyz, "mem", options);
  EXPECT_EQ(r.cloud.size(), 600000u);
  ASSERT_GE(fractions.size(), 3u);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_GT(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_LT(fractions.size(), 300u);
}

TEST(XyzWrite, HeaderAndRowsExactText) {
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(1.5f, -2, 3.25f), Vec3f(0.1f, 0, 1e-3f)};
  c.normals = {Vec3f(0, 0, 1), Vec3f(1, 0, 0)};
  c.colours = {{255, 0, 10}, {1, 2, 3}};
  c.set_field("intensity", {7, -0.5f});
  write_cloud(dir.path("o.xyz"), c);
  EXPECT_EQ(read_text(dir.path("o.xyz")),
            "x y z nx ny nz red green blue intensity\n"
            "1.5 -2 3.25 0 0 1 255 0 10 7\n"
            "0.100000001 0 0.00100000005 1 0 0 1 2 3 -0.5\n");
  write_cloud(dir.path("o.csv"), c);
  EXPECT_EQ(read_text(dir.path("o.csv")),
            "x,y,z,nx,ny,nz,red,green,blue,intensity\n"
            "1.5,-2,3.25,0,0,1,255,0,10,7\n"
            "0.100000001,0,0.00100000005,1,0,0,1,2,3,-0.5\n");
  WriteOptions three;
  three.precision = 3;
  write_cloud(dir.path("p.xyz"), c, three);
  EXPECT_EQ(read_text(dir.path("p.xyz")).substr(40), "1.5 -2 3.25 0 0 1 255 0 10 7\n0.1 0 0.001 1 0 0 1 2 3 -0.5\n");
}

TEST(XyzWrite, RoundTripKeepsEveryArrayExactly) {
  TempDir dir;
  Cloud c;
  for (int i = 0; i < 50; ++i) {
    c.points.emplace_back(0.1f * i - 2.3f, std::sqrt(float(i)), -1.0f / (i + 1));
    c.normals.push_back(Vec3f(1, float(i), 2).normalized());
    c.colours.push_back({std::uint8_t(i), std::uint8_t(255 - i), std::uint8_t(i * 3)});
  }
  std::vector<float> k1(50), flag(50);
  for (int i = 0; i < 50; ++i) k1[i] = 1.0f / 3.0f * i, flag[i] = float(i % 2);
  c.set_field("k1", k1);
  c.set_field("flag", flag);
  for (const char* name : {"r.xyz", "r.txt", "r.csv", "r.asc"}) {  // .pts holds less: PtsWrite
    write_cloud(dir.path(name), c);
    const auto r = read_cloud(dir.path(name));
    ASSERT_EQ(r.cloud.size(), c.size()) << name;
    EXPECT_EQ(r.cloud.points, c.points) << name;
    EXPECT_EQ(r.cloud.colours, c.colours) << name;
    ASSERT_EQ(r.cloud.normals.size(), c.size()) << name;
    for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR((r.cloud.normals[i] - c.normals[i]).norm(), 0, 3e-7) << name;  // renormalised
    ASSERT_EQ(field_names(r.cloud), (std::vector<std::string>{"k1", "flag"})) << name;
    EXPECT_EQ(r.cloud.fields[0].values, k1) << name;
    EXPECT_EQ(r.cloud.fields[1].values, flag) << name;
    EXPECT_TRUE(r.report.warnings.empty()) << name;
  }
}

TEST(XyzWrite, RoundTripKeepsGeoreferencedPrecision) {
  TempDir dir;
  Cloud c;
  c.origin = Vec3d(651234.0, 5402311.0, 250.0);
  c.points = {Vec3f(0.001f, -0.002f, 0.5f), Vec3f(12.345678f, 98.765432f, -3.25f)};
  write_cloud(dir.path("geo.xyz"), c);
  const std::string text = read_text(dir.path("geo.xyz"));
  EXPECT_EQ(text, "x y z\n651234.001 5402310.998 250.5\n651246.3456783295 5402409.765434265 246.75\n");
  const auto r = read_cloud(dir.path("geo.xyz"));
  ASSERT_EQ(r.cloud.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    // The reader picks its own origin (651000, 5402000, 0): local values of a few hundred metres
    // in float keep about 2e-5 m.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.cloud.world(i)[k], c.world(i)[k], 3e-5) << i << " " << k;
}

TEST(XyzWrite, RestoresSourceOrderAndSanitisesFieldNames) {
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(2, 0, 0), Vec3f(0, 0, 0), Vec3f(1, 0, 0)};
  c.input_order = {2, 0, 1};
  c.set_field("my field", {2, 0, 1});
  c.set_field("x", {20, 0, 10});
  c.set_field("7", {0, 0, 0});
  write_cloud(dir.path("o.xyz"), c);
  EXPECT_EQ(read_text(dir.path("o.xyz")),
            "x y z my_field field_x field_7\n0 0 0 0 0 0\n1 0 0 1 10 0\n2 0 0 2 20 0\n");
  const auto r = read_cloud(dir.path("o.xyz"));
  EXPECT_EQ(field_names(r.cloud), (std::vector<std::string>{"my_field", "field_x", "field_7"}));
}

TEST(PtsWrite, LeicaCountLineThenItsLayoutsReadBack) {
  // Leica PTS starts with the point count (a header line of names made Open3D read 0 points);
  // the rows are x y z [intensity] [r g b], the layouts readers tell apart by column count.
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(1.5f, 2.25f, 3), Vec3f(4, 5, 6)};
  write_cloud(dir.path("a.pts"), c);
  EXPECT_EQ(read_text(dir.path("a.pts")), "2\n1.5 2.25 3\n4 5 6\n");
  c.colours = {{255, 0, 10}, {1, 2, 3}};
  write_cloud(dir.path("b.pts"), c);
  EXPECT_EQ(read_text(dir.path("b.pts")), "2\n1.5 2.25 3 255 0 10\n4 5 6 1 2 3\n");
  c.set_field("Intensity", {0.25f, -7});
  c.set_field("k1", {1, 2});
  c.normals = {Vec3f(0, 0, 1), Vec3f(1, 0, 0)};
  const WriteReport report = write_cloud(dir.path("c.pts"), c);
  EXPECT_EQ(read_text(dir.path("c.pts")), "2\n1.5 2.25 3 0.25 255 0 10\n4 5 6 -7 1 2 3\n");
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_CONTAINS(report.warnings[0], "c.pts: PTS cannot hold normals, 1 scalar field(s); left out");
  for (const char* name : {"a.pts", "b.pts", "c.pts"}) {
    const auto r = read_cloud(dir.path(name));
    EXPECT_EQ(r.cloud.points, c.points) << name;
    EXPECT_TRUE(r.report.warnings.empty()) << name;
  }
  const auto r = read_cloud(dir.path("c.pts"));
  EXPECT_EQ(r.cloud.colours, c.colours);
  ASSERT_NE(r.cloud.field("intensity"), nullptr);
  EXPECT_EQ(r.cloud.field("intensity")->values, (std::vector<float>{0.25f, -7}));
}
