// How readers choose the cloud's origin (the median of the first points, not the first point) and
// keep the coordinates float32 cannot hold (Cloud::exact): far first points, georeferenced scans,
// clouds far apart, every writer giving exact points back.
#include <cloudcurves/core/error.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/cloud_io.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

using namespace cloudcurves;

namespace {

using test::TempDir;

ReadResult read_text_as(const std::string& text, CloudFormat format, const std::string& name,
                        const ReadOptions& options = {}) {
  std::istringstream in(text);
  return read_cloud(in, format, name, options);
}

// A georeferenced scan: n points of a 100 m x 100 m terrain patch near (651234, 5402311, 250),
// printed in millimetres; `truth` gets the values as printed.
std::string georeferenced_xyz(std::size_t n, std::vector<Vec3d>& truth) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0, 100);
  std::string text;
  char line[96];
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 651234.0 + u(random), y = 5402311.0 + u(random), z = 250.0 + 0.1 * u(random);
    std::snprintf(line, sizeof line, "%.3f %.3f %.3f\n", x, y, z);
    text += line;
    double a, b, c;
    std::sscanf(line, "%lf %lf %lf", &a, &b, &c);
    truth.emplace_back(a, b, c);
  }
  return text;
}

double worst_float_error(const Cloud& cloud, const std::vector<Vec3d>& truth, std::size_t from) {
  double worst = 0;
  for (std::size_t i = from; i < cloud.size(); ++i)
    worst = std::max(worst, (cloud.origin + cloud.points[i].cast<double>() - truth[i]).cwiseAbs().maxCoeff());
  return worst;
}

}  // namespace

TEST(CloudOrigin, AFarFirstPointLeavesTheOthersExact) {
  // The origin used to be the first point: 1e20 turned 1 2 3 into -2004087734272 2 3.
  const ReadResult r = read_text_as("1e20 0 0\n1 2 3\n4 5 6\n", CloudFormat::xyz, "far.xyz");
  ASSERT_EQ(r.cloud.size(), 3u);
  EXPECT_EQ(r.cloud.origin, Vec3d::Zero());  // the median (4, 2, 3) needs no shift
  EXPECT_EQ(r.cloud.world(1), Vec3d(1, 2, 3));
  EXPECT_EQ(r.cloud.world(2), Vec3d(4, 5, 6));
  EXPECT_EQ(r.cloud.world(0).x(), static_cast<double>(1e20f));  // float holds "1e20" to its one digit
}

TEST(CloudOrigin, AZeroFirstPointDoesNotSpoilAGeoreferencedScan) {
  std::vector<Vec3d> truth = {Vec3d::Zero()};
  const std::string text = "0 0 0\n" + georeferenced_xyz(2000, truth);
  const ReadResult r = read_text_as(text, CloudFormat::xyz, "geo.xyz");
  ASSERT_EQ(r.cloud.size(), truth.size());
  // The origin is near the scan, so float32 keeps every scan point to well under a millimetre
  // (the first point as origin, 0 0 0, left float32 steps of 0.5 m at 5.4e6).
  EXPECT_LT((r.cloud.origin - Vec3d(651284, 5402361, 255)).cwiseAbs().maxCoeff(), 1000.0);
  EXPECT_LT(worst_float_error(r.cloud, truth, 1), 1e-4);
  EXPECT_EQ(r.cloud.world(0), Vec3d::Zero());  // a whole number of float steps from the origin
  EXPECT_TRUE(r.cloud.exact.empty());
}

TEST(CloudOrigin, AFarPointFloatCannotHoldIsKeptExactlyWithOneWarning) {
  std::vector<Vec3d> truth = {Vec3d(0.1, 0.2, 0.3)};
  const ReadResult r = read_text_as("0.1 0.2 0.3\n" + georeferenced_xyz(2000, truth), CloudFormat::xyz, "geo.xyz");
  ASSERT_EQ(r.cloud.exact.size(), 1u);  // 651000 - 0.1 is no float; the scan points are
  EXPECT_EQ(r.cloud.exact[0].source, 0u);
  EXPECT_EQ(r.cloud.world(0), truth[0]);
  EXPECT_GT((r.cloud.origin + r.cloud.points[0].cast<double>() - truth[0]).norm(), 1e-3);  // float32 alone
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_NE(r.report.warnings[0].find("geo.xyz: 1 point(s) lie far from the others"), std::string::npos)
      << r.report.warnings[0];
}

TEST(CloudOrigin, AMinorityOfFarPointsFirstCannotMoveTheOrigin) {
  std::string text;
  for (int i = 0; i < 10; ++i) text += "1e7 1e7 1e7\n";
  for (int i = 0; i < 100; ++i) text += std::to_string(i) + ".25 0.5 -" + std::to_string(i) + ".75\n";
  const ReadResult r = read_text_as(text, CloudFormat::xyz, "mixed.xyz");
  EXPECT_EQ(r.cloud.origin, Vec3d::Zero());
  for (int i = 0; i < 100; ++i) EXPECT_EQ(r.cloud.world(10 + i), Vec3d(i + 0.25, 0.5, -(i + 0.75)));
  EXPECT_TRUE(r.cloud.exact.empty());  // 1e7 is a float too
}

TEST(CloudOrigin, PlainTextKeepsNoExactPoints) {
  // Digits float32 holds: no extra memory, no warning (the common case).
  const ReadResult r = read_text_as("1.1 2.2 3.3\n0.3 -7.25 1e-3\n123.456 0.001 42\n", CloudFormat::xyz, "plain.xyz");
  EXPECT_TRUE(r.cloud.exact.empty());
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(CloudOrigin, DigitsFinerThanFloatAreKeptWithoutAWarning) {
  // More digits than float32 has, at the cloud's own scale: kept exactly for writing, but no
  // warning, as no point is far off (float32 is as good here as it gets).
  const ReadResult r = read_text_as("123.456789012 0.5 1\n-17.000000001 2 3\n4 5 6\n", CloudFormat::xyz, "fine.xyz");
  EXPECT_EQ(r.cloud.exact.size(), 2u);
  EXPECT_EQ(r.cloud.world(0).x(), 123.456789012);
  EXPECT_TRUE(r.report.warnings.empty()) << r.report.warnings[0];
}

TEST(CloudOrigin, DigitsBeyondFloatAreKeptAndWrittenBackInEveryFormat) {
  // Two points 7e6 apart: no origin lets float32 hold both; 5000000.123 came back as 5000000.
  const std::string text = "0 0 0\n5000000.123 5000000.456 1\n";
  const ReadResult r = read_text_as(text, CloudFormat::xyz, "two.xyz");
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.world(1), Vec3d(5000000.123, 5000000.456, 1));
  TempDir dir;
  for (const char* name : {"o.xyz", "o.csv", "o.pts", "o.ply", "o.pcd", "o.off", "o.obj"})
    for (bool ascii : {false, true}) {
      WriteOptions w;
      w.ascii = ascii;
      write_cloud(dir.path(name), r.cloud, w);
      const ReadResult back = read_cloud(dir.path(name));
      ASSERT_EQ(back.cloud.size(), 2u) << name;
      EXPECT_EQ(back.cloud.world(0), Vec3d::Zero()) << name << (ascii ? " ascii" : "");
      EXPECT_EQ(back.cloud.world(1), Vec3d(5000000.123, 5000000.456, 1)) << name << (ascii ? " ascii" : "");
    }
  WriteOptions w;
  w.ascii = true;
  write_cloud(dir.path("o.xyz"), r.cloud, w);
  EXPECT_EQ(test::read_text(dir.path("o.xyz")), "x y z\n0 0 0\n5000000.123 5000000.456 1\n");
}

TEST(CloudOrigin, BinaryDoublesAreKeptBitForBit) {
  // A binary double is as precise as the file gets: any float32 difference counts.
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                    "property double z\nend_header\n";
  const double values[6] = {0.1, 0.2, 0.3, 1.0 / 3, 2.5, -4};
  ply.append(reinterpret_cast<const char*>(values), sizeof values);
  const ReadResult r = read_text_as(ply, CloudFormat::ply, "d.ply");
  ASSERT_EQ(r.cloud.exact.size(), 2u);  // 2.5 and -4 are floats, 1/3 is not
  TempDir dir;
  write_cloud(dir.path("d.ply"), r.cloud);
  const ReadResult back = read_cloud(dir.path("d.ply"));
  EXPECT_EQ(back.cloud.world(0), Vec3d(0.1, 0.2, 0.3));
  EXPECT_EQ(back.cloud.world(1), Vec3d(1.0 / 3, 2.5, -4));
}

TEST(CloudOrigin, OwnGeoreferencedFilesReadBackWithoutExactPoints) {
  // Written as origin + float32 in double: read again, the same origin holds them exactly.
  std::vector<Vec3d> truth;
  const ReadResult r = read_text_as(georeferenced_xyz(500, truth), CloudFormat::xyz, "geo.xyz");
  EXPECT_TRUE(r.cloud.exact.empty());
  TempDir dir;
  for (const char* name : {"g.ply", "g.pcd", "g.xyz"}) {
    write_cloud(dir.path(name), r.cloud);
    const ReadResult back = read_cloud(dir.path(name));
    EXPECT_EQ(back.cloud.origin, r.cloud.origin) << name;
    EXPECT_EQ(back.cloud.points, r.cloud.points) << name;
    EXPECT_TRUE(back.cloud.exact.empty()) << name;
  }
}

TEST(CloudOrigin, ExactPointsFollowTheirPointThroughReordering) {
  const ReadResult r = read_text_as("0.1 0.2 0.3\n5000000.123 5000000.456 1\n5000001 5000000 2\n5000002.5 5000003 3\n",
                                    CloudFormat::xyz, "r.xyz");
  Cloud cloud = r.cloud;
  ASSERT_FALSE(cloud.exact.empty());
  std::vector<Vec3d> before;
  for (std::size_t i = 0; i < cloud.size(); ++i) before.push_back(cloud.world(i));
  index_cloud(cloud);  // stores the points in tree order
  ASSERT_FALSE(cloud.input_order.empty());
  for (std::size_t i = 0; i < cloud.size(); ++i) EXPECT_EQ(cloud.world(i), before[cloud.input_order[i]]) << i;
  TempDir dir;
  write_cloud(dir.path("r.xyz"), cloud);  // back in source order, exact where read so
  const ReadResult back = read_cloud(dir.path("r.xyz"));
  for (std::size_t i = 0; i < back.cloud.size(); ++i) EXPECT_EQ(back.cloud.world(i), before[i]) << i;
}

TEST(CloudOrigin, HeldBackPointsKeepTheirLineInStrictMessages) {
  // The first points wait for the origin; an error found then still names the right line.
  ReadOptions strict;
  strict.strict = true;
  try {
    read_text_as("1 2 3\n4 5 6\n1e300 0 0\n7 8 9\n", CloudFormat::xyz, "s.xyz", strict);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.xyz: line 3: coordinate beyond float range"), std::string::npos) << e.what();
  }
}

TEST(CloudOrigin, ValidateRefusesABadExactList) {
  Cloud c;
  c.points = {Vec3f(0, 0, 0), Vec3f(1, 1, 1)};
  c.exact = {{1, Vec3d(1, 1, 1)}, {0, Vec3d(0, 0, 0)}};
  EXPECT_THROW(c.validate(), Error);
  c.exact = {{2, Vec3d(1, 1, 1)}};
  EXPECT_THROW(c.validate(), Error);
  c.exact = {{1, Vec3d(1, 1, 1)}};
  EXPECT_NO_THROW(c.validate());
}
