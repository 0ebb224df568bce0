// OFF and OBJ vertex readers and writers: the header variants MeshLab, Geomview and Blender
// write, faces counted, the errors, and round trips.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace cloudcurves;
namespace fs = std::filesystem;

namespace {

using test::TempDir;

using test::read_text;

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
  EXPECT_EQ(c.world(i), Vec3d(x, y, z)) << "point " << i;
}

const char* kCube = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";

}  // namespace

TEST(OffRead, PlainWithCommentsAndFaces) {
  TempDir dir;
  const auto r = read_cloud(dir.write("m.off", std::string("OFF\n# made by hand\n\n4 2 0\n") + kCube +
                                                   "# faces\n3 0 1 2\n3 0 2 3 # trailing\n"));
  ASSERT_EQ(r.cloud.size(), 4u);
  expect_point(r.cloud, 2, 1, 1, 0);
  EXPECT_EQ(r.report.faces, 2u);
  EXPECT_EQ(r.report.format, CloudFormat::off);
  EXPECT_EQ(r.report.encoding, "ascii");
  EXPECT_TRUE(r.report.warnings.empty());
  EXPECT_FALSE(r.cloud.has_colours());
}

TEST(OffRead, CountsOnTheHeaderLineAndCrlf) {
  TempDir dir;
  const auto r = read_cloud(dir.write("m.off", "OFF 2 0 0\r\n1.5 -2 3e2\r\n4 5 6\r\n"));
  ASSERT_EQ(r.cloud.size(), 2u);
  expect_point(r.cloud, 0, 1.5, -2, 300);
  EXPECT_EQ(r.report.faces, 0u);
  const auto two = read_cloud(dir.write("n.off", "OFF\n1 0\n7 8 9\n"));  // edge count left out
  expect_point(two.cloud, 0, 7, 8, 9);
}

TEST(OffRead, CoffIntegerAndFloatColours) {
  TempDir dir;
  const auto ints = read_cloud(dir.write("c.off", "COFF\n2 0 0\n0 0 0 255 0 10 255\n1 1 1 0 128 255 255\n"));
  ASSERT_TRUE(ints.cloud.has_colours());
  EXPECT_EQ(ints.cloud.colours[0], (Rgb8{255, 0, 10}));
  EXPECT_EQ(ints.cloud.colours[1], (Rgb8{0, 128, 255}));
  const auto floats = read_cloud(dir.write("f.off", "COFF\n2 0 0\n0 0 0 1.0 0.5 0 1\n1 1 1 0.2 0.4 0.6\n"));
  EXPECT_EQ(floats.cloud.colours[0], (Rgb8{255, 128, 0}));
  EXPECT_EQ(floats.cloud.colours[1], (Rgb8{51, 102, 153}));
  EXPECT_TRUE(floats.report.warnings.empty());
}

TEST(OffRead, NoffAndNcoffVariants) {
  TempDir dir;
  const auto n = read_cloud(dir.write("n.off", "NOFF\n2 0 0\n0 0 0 0 0 2\n1 1 1 0 -1 0\n"));
  ASSERT_TRUE(n.cloud.has_normals());
  EXPECT_EQ(n.cloud.normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(n.cloud.normals[1], Vec3f(0, -1, 0));
  for (const char* keyword : {"NCOFF", "CNOFF"}) {
    const auto nc = read_cloud(dir.write("nc.off", std::string(keyword) + "\n1 1 0\n1 2 3 1 0 0 10 20 30 255\n3 0 0 0\n"));
    ASSERT_EQ(nc.cloud.size(), 1u) << keyword;
    expect_point(nc.cloud, 0, 1, 2, 3);
    EXPECT_EQ(nc.cloud.normals[0], Vec3f(1, 0, 0)) << keyword;
    EXPECT_EQ(nc.cloud.colours[0], (Rgb8{10, 20, 30})) << keyword;
    EXPECT_EQ(nc.report.faces, 1u) << keyword;
  }
  const auto st = read_cloud(dir.write("st.off", "STOFF\n1 0 0\n1 2 3 0.5 0.5\n"));
  expect_point(st.cloud, 0, 1, 2, 3);
}

TEST(OffRead, TruncatedFaceSectionIsAWarning) {
  TempDir dir;
  const std::string path = dir.write("t.off", std::string("OFF\n4 3 0\n") + kCube + "3 0 1 2\n");
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.size(), 4u);
  EXPECT_EQ(r.report.faces, 1u);
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_CONTAINS(r.report.warnings[0], path);
  EXPECT_CONTAINS(r.report.warnings[0], "3 faces");
}

TEST(OffRead, NanVertexDroppedOrRefused) {
  TempDir dir;
  const std::string path = dir.write("nan.off", "OFF\n3 0 0\n0 0 0\nnan 1 1\n2 2 2\n");
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.report.dropped_nonfinite, 1u);
  expect_point(r.cloud, 1, 2, 2, 2);
  ReadOptions strict;
  strict.strict = true;
  EXPECT_CONTAINS(error_of([&] { read_cloud(path, strict); }), path + ": line 4");
}

TEST(OffError, BadInputNamesFileAndLine) {
  TempDir dir;
  const struct {
    const char* content;
    const char* expected;
  } cases[] = {
      {"PLY\n3 0 0\n", ": line 1: missing OFF header"},
      {"# only\n\n", ": missing OFF header"},
      {"\n4OFF\n1 0 0\n0 0 0 0\n", ": line 2:"},
      {"OFF BINARY\n", ": line 1: binary OFF"},
      {"OFF\n", ": line 1: missing the counts"},
      {"OFF\n3 x 0\n", ": line 2: bad face count 'x'"},
      {"OFF\n-3 0 0\n", ": line 2: bad vertex count '-3'"},
      {"OFF\n3\n", ": line 2: expected the counts"},
      {"OFF\n3 0 0\n0 0 0\n1 1 1\n", ": line 4: the file ends after 2 of 3 vertices"},
      {"OFF\n2 0 0\n0 0 0\n1 1a 1\n", ": line 4: '1a' is not a number"},
      {"OFF\n1 0 0\n0 0\n", ": line 3: a vertex line of OFF needs 3 values, found 2"},
      {"COFF\n1 0 0\n0 0 0 1 1\n", ": line 3: a vertex line of COFF needs 6 values"},
      {"OFF\n99999999999 0 0\n", ": line 2: vertex count '99999999999' is out of range"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.write("bad.off", c.content);
    EXPECT_CONTAINS(error_of([&] { read_cloud(path); }), path + std::string(c.expected));
  }
}

TEST(OffWrite, ExactTextAndRoundTrip) {
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(1, 2, 3), Vec3f(-0.5f, 0.25f, 1e-3f)};
  c.colours = {{1, 2, 3}, {4, 5, 6}};  // OFF keeps positions only
  write_cloud(dir.path("o.off"), c);
  EXPECT_EQ(read_text(dir.path("o.off")), "OFF\n2 0 0\n1 2 3\n-0.5 0.25 0.00100000005\n");
  const auto r = read_cloud(dir.path("o.off"));
  EXPECT_EQ(r.cloud.points, c.points);

  Cloud geo;
  geo.origin = Vec3d(430000, 5200000, 0);
  geo.points = {Vec3f(1.25f, -3.5f, 100.125f), Vec3f(0.001f, 0.002f, 0.003f)};
  write_cloud(dir.path("g.off"), geo);
  const auto g = read_cloud(dir.path("g.off"));
  ASSERT_EQ(g.cloud.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g.cloud.world(i)[k], geo.world(i)[k], 1e-6) << i << " " << k;
}

TEST(ObjRead, VerticesNormalsFacesAndIgnoredRecords) {
  TempDir dir;
  const auto r = read_cloud(dir.write("m.obj",
                                      "# Blender\nmtllib m.mtl\no Cube\n"
                                      "v 1 0 0\nv 0 1 0\nv 0 0 1.5\n"
                                      "vt 0 0\nvt 1 0\nvn 2 0 0\nvn 0 1 0\nvn 0 0 -1\n"
                                      "g part\nusemtl red\ns off\nf 1/1/1 2/2/2 3/1/3\nf 1 2 3\nl 1 2\n"
                                      "\tv  4 5 6\nvn 0 1 0\n"));
  ASSERT_EQ(r.cloud.size(), 4u);
  expect_point(r.cloud, 2, 0, 0, 1.5);
  expect_point(r.cloud, 3, 4, 5, 6);
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.normals[0], Vec3f(1, 0, 0));
  EXPECT_EQ(r.cloud.normals[2], Vec3f(0, 0, -1));
  EXPECT_EQ(r.report.faces, 2u);
  EXPECT_EQ(r.report.format, CloudFormat::obj);
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(ObjRead, MeshLabVertexColoursAndWeights) {
  TempDir dir;
  const auto c = read_cloud(dir.write("c.obj", "v 1 2 3 1 0 0.5\nv 4 5 6 0.2 0.4 0.6\n"));
  ASSERT_TRUE(c.cloud.has_colours());
  EXPECT_EQ(c.cloud.colours[0], (Rgb8{255, 0, 128}));
  EXPECT_EQ(c.cloud.colours[1], (Rgb8{51, 102, 153}));
  const auto bytes = read_cloud(dir.write("b.obj", "v 1 2 3 255 0 1\nv 4 5 6 0 1 0\n"));  // a file of 0..255
  EXPECT_EQ(bytes.cloud.colours[0], (Rgb8{255, 0, 1}));
  EXPECT_EQ(bytes.cloud.colours[1], (Rgb8{0, 1, 0}));
  const auto w = read_cloud(dir.write("w.obj", "v 1 2 3 0.5\nv 4 5 6 1\n"));  // x y z w
  expect_point(w.cloud, 0, 1, 2, 3);
  EXPECT_FALSE(w.cloud.has_colours());
  const auto seven = read_cloud(dir.write("s.obj", "v 1 2 3 0 1 0 0.5\n"));  // x y z r g b a
  EXPECT_EQ(seven.cloud.colours[0], (Rgb8{0, 255, 0}));
}

TEST(ObjRead, MismatchedNormalsAndColoursAreIgnoredWithWarnings) {
  TempDir dir;
  const std::string path = dir.write("m.obj", "v 0 0 0 1 0 0\nv 1 1 1\nvn 0 0 1\n");
  const auto r = read_cloud(path);
  EXPECT_EQ(r.cloud.size(), 2u);
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_FALSE(r.cloud.has_colours());
  ASSERT_EQ(r.report.warnings.size(), 2u);
  EXPECT_CONTAINS(r.report.warnings[0], path + ": 1 'vn' records for 2 vertices");
  EXPECT_CONTAINS(r.report.warnings[1], path + ": only 1 of 2");
}

TEST(ObjRead, NanVertexDroppedWithItsNormalOrRefused) {
  TempDir dir;
  const std::string path = dir.write("n.obj", "v 0 0 0\nv nan 0 0\nv 2 2 2\nvn 1 0 0\nvn 0 1 0\nvn 0 0 1\n");
  const auto r = read_cloud(path);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.report.dropped_nonfinite, 1u);
  expect_point(r.cloud, 1, 2, 2, 2);
  EXPECT_EQ(r.cloud.normals[1], Vec3f(0, 0, 1));
  ReadOptions strict;
  strict.strict = true;
  EXPECT_CONTAINS(error_of([&] { read_cloud(path, strict); }), path + ": line 2");
}

TEST(ObjError, BadRecordsNameFileAndLine) {
  TempDir dir;
  const struct {
    const char* content;
    const char* expected;
  } cases[] = {
      {"v 1 2 3\nv 1 x 3\n", ": line 2: 'x' in a 'v' record is not a number"},
      {"# c\nv 1 2\n", ": line 2: a 'v' record has 2 values"},
      {"v 1 2 3 4 5\n", ": line 1: a 'v' record has 5 values"},
      {"v 1 2 3\nvn 0 0\n", ": line 2: a 'vn' record has 2 values"},
      {"v 1 2 3\nvn 0 0 1e\n", ": line 2: '1e' in a 'vn' record"},
      {"f 1 2 3\n", ": the file holds no points"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.write("bad.obj", c.content);
    EXPECT_CONTAINS(error_of([&] { read_cloud(path); }), path + std::string(c.expected));
  }
}

TEST(ObjWrite, ExactTextAndRoundTripWithNormals) {
  TempDir dir;
  Cloud c;
  c.points = {Vec3f(1, 2, 3), Vec3f(-0.5f, 0.25f, 0.1f)};
  c.normals = {Vec3f(0, 0, 1), Vec3f(0.6f, 0.8f, 0)};
  write_cloud(dir.path("o.obj"), c);
  EXPECT_EQ(read_text(dir.path("o.obj")),
            "# cloudcurves: 2 vertices with normals\nv 1 2 3\nv -0.5 0.25 0.100000001\nvn 0 0 1\n"
            "vn 0.600000024 0.800000012 0\n");
  const auto r = read_cloud(dir.path("o.obj"));
  EXPECT_EQ(r.cloud.points, c.points);
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_NEAR((r.cloud.normals[1] - c.normals[1]).norm(), 0, 1e-7);

  Cloud geo;
  geo.origin = Vec3d(-2500000, 0, 12000);
  geo.points = {Vec3f(0.5f, 0.25f, -0.125f)};
  write_cloud(dir.path("g.obj"), geo);
  EXPECT_EQ(read_text(dir.path("g.obj")), "# cloudcurves: 1 vertices\nv -2499999.5 0.25 11999.875\n");
  const auto g = read_cloud(dir.path("g.obj"));
  EXPECT_EQ(g.cloud.world(0), Vec3d(-2499999.5, 0.25, 11999.875));
}
