// The vocabulary (names.h): the names are a contract of the command line, the API and the files.
#include <cloudcurves/core/error.h>
#include <cloudcurves/names.h>

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace cloudcurves;

namespace {

template <class E>
void expect_round_trip() {
  std::set<std::string> seen;
  for (const Name<E>& n : names<E>()) {
    EXPECT_TRUE(seen.insert(n.name).second) << "twice: " << n.name;
    EXPECT_EQ(parse_name<E>(n.name), n.value) << n.name;
    EXPECT_STREQ(name_of(n.value), n.name);
    EXPECT_NE(std::string(n.description), "") << n.name;
  }
  EXPECT_FALSE(names<E>().empty());
}

}  // namespace

TEST(Names, EveryTableRoundTrips) {
  expect_round_trip<DrawMode>();
  expect_round_trip<ProjectionMethod>();
  expect_round_trip<ProjectionStatus>();
  expect_round_trip<CurveStatus>();
  expect_round_trip<FeatureType>();
  expect_round_trip<JunctionRule>();
  expect_round_trip<IllustrationStyle>();
  expect_round_trip<PointStatus>();
  expect_round_trip<NormalMethod>();
  expect_round_trip<OrientationMethod>();
  expect_round_trip<SmoothingMethod>();
}

// The spellings scripts, saved designs and the web page rely on.
TEST(Names, TheContractSpellings) {
  EXPECT_EQ(name_list<DrawMode>(), "explicit, subdivide, smooth, spline or smooth-spline");
  EXPECT_STREQ(to_string(DrawMode::smooth_spline), "smooth-spline");
  EXPECT_STREQ(to_string(ProjectionStatus::cloud_point), "cloud-point");
  EXPECT_STREQ(to_string(ProjectionStatus::iteration_cap), "iteration-cap");
  EXPECT_STREQ(to_string(ProjectionMethod::robust), "robust");
  EXPECT_STREQ(to_string(CurveStatus::partial), "partial");
  EXPECT_STREQ(to_string(FeatureType::valley), "valley");
  EXPECT_STREQ(to_string(JunctionRule::continue_), "continue");
  EXPECT_STREQ(to_string(IllustrationStyle::analysis), "analysis");
  EXPECT_STREQ(status_name(PointStatus::too_few_neighbours), "too-few-neighbours");
  EXPECT_STREQ(name_of(OrientationMethod::input_normals), "input");
  EXPECT_EQ(all_names<ProjectionMethod>(), (std::vector<std::string>{"robust", "paper"}));
}

TEST(Names, AnUnknownNameIsRefusedWithTheList) {
  try {
    parse_name<DrawMode>("smooth_spline");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown mode \"smooth_spline\" (expected explicit, subdivide, smooth, spline or smooth-spline)");
  }
  EXPECT_THROW(parse_name<IllustrationStyle>("pretty"), Error);
  EXPECT_THROW(parse_name<ProjectionStatus>(""), Error);
}
