// Triangle meshes from OFF and OBJ, and clouds sampled from them: faces and polygons read right,
// points on the faces and uniform by area, the errors.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/sample/mesh_sampler.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "support/temp_dir.h"

using namespace cloudcurves;
using test::TempDir;

namespace {

// The unit cube as six quads, outward winding.
const char* kCubeOff =
    "OFF\n# a cube\n8 6 12\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3 255 0 0\n";

std::string error_of(const std::string& path) {
  try {
    read_triangle_mesh(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MeshRead, OffQuadsBecomeTriangleFans) {
  TempDir dir;
  const TriangleMesh mesh = read_triangle_mesh(dir.write("cube.off", kCubeOff));
  ASSERT_EQ(mesh.vertices.size(), 8u);
  ASSERT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(mesh.triangles[0], (std::array<std::uint32_t, 3>{0, 3, 2}));
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 1}));
  double area = 0;
  for (const auto& t : mesh.triangles)
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  EXPECT_NEAR(area, 6.0, 1e-12);
}

TEST(MeshRead, ObjFaceSyntaxesAndNegativeIndices) {
  TempDir dir;
  const std::string obj =
      "# two triangles and a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/1\nf 1//1 3//1 4//1\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf -4 -3 -2 -1\n";
  const TriangleMesh mesh = read_triangle_mesh(dir.write("m.obj", obj));
  ASSERT_EQ(mesh.vertices.size(), 8u);
  ASSERT_EQ(mesh.triangles.size(), 4u);
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(mesh.triangles[2], (std::array<std::uint32_t, 3>{4, 5, 6}));
  EXPECT_EQ(mesh.triangles[3], (std::array<std::uint32_t, 3>{4, 6, 7}));
}

TEST(MeshRead, ErrorsNameTheFileAndLine) {
  TempDir dir;
  EXPECT_NE(error_of(dir.write("a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")).find("a.off: line 6: face vertex 3 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")).find("at least 3 vertices"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("c.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")).find("ends after 1 of 2 faces"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("d.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n")).find("announces 4 vertices but lists 3"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("e.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")).find("has no faces"), std::string::npos);
  EXPECT_NE(error_of(dir.write("f.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")).find("non-finite"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("g.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n")).find("g.obj: line 4: 'x' is not a vertex reference"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("h.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n")).find("not a vertex reference"),
            std::string::npos);
  EXPECT_NE(error_of(dir.write("i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n")).find("out of range"), std::string::npos);
  EXPECT_NE(error_of(dir.write("j.xyz", "0 0 0\n")).find("OFF or OBJ"), std::string::npos);
}

TEST(MeshSample, PointsLieOnTheFacesUniformlyByArea) {
  // A unit square (two triangles) beside a 2 x 1 rectangle at z = 1: a third of the points on
  // the square, two thirds on the rectangle, each face by its area.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 1}, {2, 1, 1}, {0, 1, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  sample::SampleOptions o;
  o.points = 60000;
  o.seed = 3;
  o.normals = true;
  const Cloud cloud = sample::sample_mesh(mesh, o);
  ASSERT_EQ(cloud.size(), o.points);
  const ScalarField* face = cloud.field("face");
  ASSERT_NE(face, nullptr);
  std::size_t counts[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int f = static_cast<int>(face->values[i]);
    ASSERT_GE(f, 0);
    ASSERT_LT(f, 4);
    ++counts[f];
    const Vec3f p = cloud.points[i];
    const float z = f < 2 ? 0.f : 1.f;
    EXPECT_EQ(p.z(), z);
    EXPECT_GE(p.x(), 0.f);
    EXPECT_LE(p.x(), f < 2 ? 1.f : 2.f);
    EXPECT_GE(p.y(), 0.f);
    EXPECT_LE(p.y(), 1.f);
    // Triangle 0 is below the diagonal y = x (scaled by 2 on the rectangle), triangle 1 above.
    const float diagonal = f < 2 ? p.x() : p.x() / 2;
    if (f % 2 == 0) {
      EXPECT_LE(p.y(), diagonal + 1e-6f);
    } else {
      EXPECT_GE(p.y(), diagonal - 1e-6f);
    }
    EXPECT_NEAR(cloud.normals[i].z(), 1.0f, 1e-6f);
  }
  // Binomial counts: expected 10000 / 10000 / 20000 / 20000, standard deviation below 120.
  const double expected[4] = {10000, 10000, 20000, 20000};
  for (int f = 0; f < 4; ++f) EXPECT_NEAR(static_cast<double>(counts[f]), expected[f], 600) << "face " << f;
  // Uniform within a face: the mean of triangle 0's points is its centroid (2/3, 1/3).
  Vec3d mean = Vec3d::Zero();
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (face->values[i] == 0) mean += cloud.points[i].cast<double>();
  mean /= static_cast<double>(counts[0]);
  EXPECT_NEAR(mean.x(), 2.0 / 3, 0.01);
  EXPECT_NEAR(mean.y(), 1.0 / 3, 0.01);
}

TEST(MeshSample, DeterministicBySeedAndShiftsLargeCoordinates) {
  TriangleMesh mesh;
  mesh.vertices = {{596000, 243000, 70}, {596010, 243000, 70}, {596000, 243010, 75}};
  mesh.triangles = {{0, 1, 2}};
  sample::SampleOptions o;
  o.points = 5000;
  const Cloud a = sample::sample_mesh(mesh, o), b = sample::sample_mesh(mesh, o);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.origin, Vec3d(596000, 243000, 0));
  // Every point on the triangle's plane to float precision of the local frame.
  const Vec3d n = (mesh.vertices[1] - mesh.vertices[0]).cross(mesh.vertices[2] - mesh.vertices[0]).normalized();
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR((a.world(i) - mesh.vertices[0]).dot(n), 0.0, 1e-4);
}

TEST(MeshSample, ZeroAreaAndBadIndicesThrow) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  mesh.triangles = {{0, 1, 2}};
  EXPECT_THROW(sample::sample_mesh(mesh, {}), Error);
  mesh.triangles = {{0, 1, 5}};
  EXPECT_THROW(sample::sample_mesh(mesh, {}), Error);
  mesh.triangles.clear();
  EXPECT_THROW(sample::sample_mesh(mesh, {}), Error);
}
