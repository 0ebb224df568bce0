#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/error.h>
#include <gtest/gtest.h>

using namespace cloudcurves;

TEST(Cloud, ValidateRejectsMismatchedArrays) {
  Cloud c;
  c.points = {Vec3f(0, 0, 0), Vec3f(1, 2, 3)};
  EXPECT_NO_THROW(c.validate());
  c.normals = {Vec3f(0, 0, 1)};
  EXPECT_THROW(c.validate(), Error);
  c.normals.clear();
  c.input_order = {0, 0};
  EXPECT_THROW(c.validate(), Error);
  c.input_order = {1, 0};
  EXPECT_NO_THROW(c.validate());
  EXPECT_THROW(c.set_field("k1", {1.0f}), Error);
  c.set_field("k1", {1.0f, 2.0f});
  ASSERT_NE(c.field("k1"), nullptr);
  EXPECT_EQ(c.field("k1")->values[1], 2.0f);
}

TEST(Cloud, BoundingBoxIsInWorldCoordinates) {
  Cloud c;
  c.origin = Vec3d(1000, 0, 0);
  c.points = {Vec3f(-1, 2, 3), Vec3f(4, -5, 6)};
  const Box3d b = bounding_box(c);
  EXPECT_DOUBLE_EQ(b.min.x(), 999);
  EXPECT_DOUBLE_EQ(b.max.x(), 1004);
  EXPECT_DOUBLE_EQ(b.min.y(), -5);
  EXPECT_DOUBLE_EQ(b.max.z(), 6);
  EXPECT_TRUE(bounding_box(Cloud{}).empty());
}
