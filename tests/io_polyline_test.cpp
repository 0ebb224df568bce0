// Polyline OBJ ('v' + 'l') and PLY (vertex + edge) output and reading back.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/polyline_io.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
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

using P = Eigen::Vector3d;

// Coordinates whose shortest decimal text is long: a round trip must keep every bit.
std::vector<Polyline> awkward_polylines() {
  return {
      {{P(0.1, 1.0 / 3.0, -2.0 / 7.0), P(651234.123456789, 5402311.987654321, 1e-300), P(3.141592653589793, -2.718281828459045, 1e300)}},
      {{P(0, 0, 0), P(-0.0, 5e-324, std::nextafter(1.0, 2.0))}},
      {{P(1, 2, 3), P(4, 5, 6), P(7, 8, 9), P(1, 2, 3)}},  // closed
  };
}

void expect_same(const std::vector<Polyline>& a, const std::vector<Polyline>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].points.size(), b[i].points.size()) << "polyline " << i;
    for (std::size_t j = 0; j < a[i].points.size(); ++j)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::memcmp(&a[i].points[j][k], &b[i].points[j][k], sizeof(double)), 0)
            << "polyline " << i << " point " << j << " coordinate " << k << ": " << a[i].points[j][k] << " vs "
            << b[i].points[j][k];
  }
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

}  // namespace

TEST(PolylineObj, RoundTripIsExact) {
  TempDir dir;
  const auto lines = awkward_polylines();
  write_polylines(dir.path("l.obj"), lines);
  expect_same(read_polylines(dir.path("l.obj")), lines);
  write_polylines(dir.path("UPPER.OBJ"), lines);
  expect_same(read_polylines(dir.path("UPPER.OBJ")), lines);
}

TEST(PolylineObj, ExactText) {
  TempDir dir;
  write_polylines(dir.path("l.obj"), {{{P(0, 0, 0), P(1.5, 0, -2)}}, {{P(0.1, 2, 3), P(4, 5, 6), P(7, 8, 9)}}});
  EXPECT_EQ(read_text(dir.path("l.obj")),
            "# cloudcurves polylines: 2 polylines, 5 vertices\n"
            "v 0 0 0\nv 1.5 0 -2\nv 0.1 2 3\nv 4 5 6\nv 7 8 9\n"
            "l 1 2\nl 3 4 5\n");
  write_polylines(dir.path("none.obj"), {});
  EXPECT_EQ(read_text(dir.path("none.obj")), "# cloudcurves polylines: 0 polylines, 0 vertices\n");
  EXPECT_TRUE(read_polylines(dir.path("none.obj")).empty());
}

TEST(PolylineObj, ReadsRelativeIndicesAndTextureSlots) {
  TempDir dir;
  const auto lines = read_polylines(dir.write("r.obj",
                                              "# other writer\no curve\nv 0 0 0\nv 1 0 0\nv 2 0 0 1\n"
                                              "l -3 -2 -1\nvt 0 0\nv 3 0 0\nl 4/1 1/1\n\nf 1 2 3\n"));
  ASSERT_EQ(lines.size(), 2u);
  ASSERT_EQ(lines[0].points.size(), 3u);
  EXPECT_EQ(lines[0].points[2], P(2, 0, 0));
  ASSERT_EQ(lines[1].points.size(), 2u);
  EXPECT_EQ(lines[1].points[0], P(3, 0, 0));
  EXPECT_EQ(lines[1].points[1], P(0, 0, 0));
}

TEST(PolylineObj, ReadErrorsNameFileAndLine) {
  TempDir dir;
  const struct {
    const char* content;
    const char* expected;
  } cases[] = {
      {"v 0 0 0\nv 1 1 1\nl 1 3\n", ": line 3: vertex index 3 is beyond the 2 vertices"},
      {"v 0 0 0\nl 1 x\n", ": line 2: 'x' is not a vertex index"},
      {"v 0 0 0\nv 0 0 0\nl 0 1\n", ": line 3: '0' is not a vertex index"},
      {"v 0 0 0\nl -2 -1\n", ": line 2: relative index -2"},
      {"v 0 0 0\nl 1\n", ": line 2: an 'l' record needs at least 2 vertices"},
      {"v 0 0 zz\n", ": line 1: 'zz' in a 'v' record"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.write("bad.obj", c.content);
    EXPECT_CONTAINS(error_of([&] { read_polylines(path); }), path + std::string(c.expected));
  }
}

TEST(PolylinePly, RoundTripIsExact) {
  TempDir dir;
  const auto lines = awkward_polylines();
  write_polylines(dir.path("l.ply"), lines);
  expect_same(read_polylines(dir.path("l.ply")), lines);
}

TEST(PolylinePly, BinaryLayoutIsWhatCloudCompareReads) {
  TempDir dir;
  write_polylines(dir.path("l.ply"), {{{P(0, 0, 0), P(1, 0, 0), P(1, 1, 0)}}, {{P(5, 5, 5), P(6, 6, 6)}}});
  const std::string text = read_text(dir.path("l.ply"));
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment cloudcurves polylines: 2 polylines\nelement vertex 5\n"
      "property double x\nproperty double y\nproperty double z\nelement edge 3\n"
      "property int vertex1\nproperty int vertex2\nend_header\n";
  ASSERT_EQ(text.substr(0, header.size()), header);
  ASSERT_EQ(text.size(), header.size() + 5 * 24 + 3 * 8);
  double x;
  std::memcpy(&x, text.data() + header.size() + 3 * 24, 8);  // vertex 3, x
  EXPECT_EQ(x, 5.0);
  std::int32_t edges[6];
  std::memcpy(edges, text.data() + header.size() + 5 * 24, sizeof edges);
  EXPECT_EQ(std::vector<std::int32_t>(edges, edges + 6), (std::vector<std::int32_t>{0, 1, 1, 2, 3, 4}));
}

TEST(PolylinePly, ReadsAsciiAndOtherTypesAndRebuildsChains) {
  TempDir dir;
  const auto lines = read_polylines(dir.write("a.ply",
                                              "ply\r\nformat ascii 1.0\r\ncomment by hand\r\n"
                                              "element vertex 5\r\nproperty float x\r\nproperty float y\r\n"
                                              "property float z\r\nproperty uchar red\r\n"
                                              "element face 1\r\nproperty list uchar int vertex_indices\r\n"
                                              "element edge 3\r\nproperty uint vertex1\r\nproperty uint vertex2\r\n"
                                              "end_header\r\n"
                                              "0 0 0 1\r\n1 0 0 2\r\n2 0 0 3\r\n0.5 9 9 4\r\n7 7 7 5\r\n"
                                              "3 0 1 2\r\n0 1\r\n1 2\r\n4 3\r\n"));
  ASSERT_EQ(lines.size(), 2u);
  ASSERT_EQ(lines[0].points.size(), 3u);
  EXPECT_EQ(lines[0].points[2], P(2, 0, 0));
  ASSERT_EQ(lines[1].points.size(), 2u);
  EXPECT_EQ(lines[1].points[0], P(7, 7, 7));
  EXPECT_EQ(lines[1].points[1], P(0.5, 9, 9));

  // Binary little endian with float coordinates and an unrelated list element first.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element edge 2\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  put<std::uint8_t>(bin, 2);
  put<std::int32_t>(bin, 0);
  put<std::int32_t>(bin, 1);
  for (float v : {0.f, 0.f, 0.f, 1.5f, 0.f, 0.f, 3.f, 0.25f, 0.f}) put(bin, v);
  for (std::int32_t v : {0, 1, 2, 0}) put(bin, v);  // 0-1, then 2-0: a new chain
  const auto b = read_polylines(dir.write("b.ply", bin));
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].points[1], P(1.5, 0, 0));
  EXPECT_EQ(b[1].points[0], P(3, 0.25, 0));
  EXPECT_EQ(b[1].points[1], P(0, 0, 0));
}

TEST(PolylinePly, ReadErrorsNameFileAndPlace) {
  TempDir dir;
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  std::string truncated = head;
  for (double v : {0.0, 0.0, 0.0, 1.0}) put(truncated, v);
  const std::string t = dir.write("t.ply", truncated);
  EXPECT_CONTAINS(error_of([&] { read_polylines(t); }),
                  t + ": byte " + std::to_string(head.size() + 32) + ": unexpected end of file in element 'vertex'");
  std::string range = head;
  for (double v : {0.0, 0.0, 0.0, 1.0, 1.0, 1.0}) put(range, v);
  put<std::int32_t>(range, 0);
  put<std::int32_t>(range, 2);
  const std::string r = dir.write("r.ply", range);
  EXPECT_CONTAINS(error_of([&] { read_polylines(r); }), r + ": edge 0");
  const std::string a = dir.write("a.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                  "property float z\nend_header\n0 zero 0\n");
  EXPECT_CONTAINS(error_of([&] { read_polylines(a); }), a + ": line 8: 'zero' is not a number");
  const std::string h = dir.write("h.ply", "ply\nformat ascii 1.0\nelement vertex x\n");
  EXPECT_CONTAINS(error_of([&] { read_polylines(h); }), h + ": line 3: bad element line");
  const std::string n = dir.write("n.ply", "solid\n");
  EXPECT_CONTAINS(error_of([&] { read_polylines(n); }), n + ": line 1: not a PLY file");
  const std::string e = dir.write("e.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n");
  EXPECT_CONTAINS(error_of([&] { read_polylines(e); }), e + ": line 4: the PLY header has no end_header");
}

TEST(PolylineWrite, ErrorsNameThePolylineAndLeaveNoFile) {
  TempDir dir;
  const std::vector<Polyline> good = {{{P(0, 0, 0), P(1, 1, 1)}}};
  EXPECT_CONTAINS(error_of([&] { write_polylines(dir.path("l.svg"), good); }), "unknown polyline extension '.svg'");
  EXPECT_CONTAINS(error_of([&] { read_polylines(dir.path("l.dxf")); }), "unknown polyline extension '.dxf'");
  const std::vector<Polyline> short_one = {{{P(0, 0, 0), P(1, 1, 1)}}, {{P(2, 2, 2)}}};
  EXPECT_CONTAINS(error_of([&] { write_polylines(dir.path("s.obj"), short_one); }), "polyline 1 has 1 point(s)");
  std::vector<Polyline> nan = {{{P(0, 0, 0), P(1, 1, 1)}}, {{P(0, 0, 0), P(1, 1, 1), P(2, NAN, 2)}}};
  for (const char* name : {"n.obj", "n.ply"})
    EXPECT_CONTAINS(error_of([&] { write_polylines(dir.path(name), nan); }),
                    dir.path(name) + ": polyline 1, point 2 has a non-finite coordinate");
  nan[1].points[2] = P(std::numeric_limits<double>::infinity(), 0, 0);
  EXPECT_CONTAINS(error_of([&] { write_polylines(dir.path("i.ply"), nan); }), "polyline 1, point 2");
  EXPECT_EQ(dir.file_count(), 0u);
  EXPECT_CONTAINS(error_of([&] { read_polylines(dir.path("missing.obj")); }), "missing.obj: no such file");
  EXPECT_CONTAINS(error_of([&] { write_polylines(dir.path("no/such/folder/l.obj"), good); }), "does not exist");
}
