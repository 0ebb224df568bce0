// Neighbourhoods on the point's own sheet (estimate/sheets.h): the far face of a plate thinner
// than the neighbourhood is left out, and its normals come out flat; nothing is cut on one
// surface, flat, curved, noisy or folded at a crease.
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/sheets.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "support/analytic.h"
#include "support/estimate_support.h"

namespace cloudcurves {
namespace {

using test::Indexed;
using test::sampled;

struct Sheets {
  NeighbourIndices neighbours;
  std::vector<Vec3f> before, after;  // PCA normals over all 30, and after keep_own_sheet
  std::size_t cut = 0;
  explicit Sheets(const Indexed& s) {
    neighbours = find_neighbours(*s.tree, 30);
    before = estimate_normals(s.cloud.points, neighbours);
    after = before;
    cut = keep_own_sheet(s.cloud.points, after, neighbours);
  }
};

double angle_deg(const Vec3f& a, const Vec3d& b) {
  return std::acos(std::min(1.0, std::abs(a.cast<double>().normalized().dot(b.normalized())))) * 180 / M_PI;
}

TEST(OwnSheet, TheFarFaceOfAPlateFiveSpacingsThickIsLeftOut) {
  // 40 x 30 x 1 with 15000 points: a spacing of about 0.2, the 30 nearest reach about 1.3, and
  // every point of a face has the other face within its neighbourhood's reach.
  const Vec3d size(40, 30, 1);
  const Indexed plate(sample::sample_box(size, sampled(15000, 4)));
  const double spacing = median_spacing(*plate.tree);
  ASSERT_GT(size.z() / spacing, 4.5);
  ASSERT_LT(size.z() / spacing, 5.5);
  const Sheets s(plate);
  std::size_t face_points = 0, reached = 0, rows_cut = 0, other_left = 0;
  std::vector<double> before, after;
  for (std::size_t i = 0; i < plate.cloud.size(); ++i) {
    const Vec3f& p = plate.cloud.points[i];
    const Vec3d origin_p = plate.cloud.origin + p.cast<double>();
    // A face point away from the rims (the rim faces join the two faces continuously).
    if (std::abs(std::abs(origin_p.z()) - size.z() / 2) > 1e-3) continue;
    if (std::abs(origin_p.x()) > size.x() / 2 - 3 || std::abs(origin_p.y()) > size.y() / 2 - 3) continue;
    ++face_points;
    const std::uint32_t* row = s.neighbours.row(i);
    bool any_other = false;
    for (std::size_t j = 0; j < s.neighbours.k; ++j)
      any_other |= (plate.cloud.origin.z() + plate.cloud.points[row[j]].z()) * origin_p.z() < 0;
    if (!any_other) continue;
    ++reached;
    if (s.neighbours.count(i) == s.neighbours.k) continue;
    ++rows_cut;
    for (std::size_t j = 0; j < s.neighbours.count(i); ++j)
      other_left += (plate.cloud.origin.z() + plate.cloud.points[row[j]].z()) * origin_p.z() < 0;
  }
  for (std::size_t i = 0; i < plate.cloud.size(); ++i) {
    const Vec3d p = plate.cloud.origin + plate.cloud.points[i].cast<double>();
    if (std::abs(std::abs(p.z()) - size.z() / 2) > 1e-3) continue;
    if (std::abs(p.x()) > size.x() / 2 - 3 || std::abs(p.y()) > size.y() / 2 - 3) continue;
    before.push_back(angle_deg(s.before[i], Vec3d::UnitZ()));
    after.push_back(angle_deg(s.after[i], Vec3d::UnitZ()));
  }
  SCOPED_TRACE(::testing::Message() << face_points << " face points, " << reached << " reaching the other face, "
                                    << rows_cut << " cut; normal error p90 " << test::quantile(before, 0.9)
                                    << " -> " << test::quantile(after, 0.9) << " degrees");
  ASSERT_GT(reached, face_points / 2);
  // Measured: 99.3% of the rows that reach the other face are cut, none of those keeps a point of
  // it, and the 90th percentile of the face normals' error goes from 53 degrees to 0.0.
  EXPECT_GE(static_cast<double>(rows_cut), 0.97 * static_cast<double>(reached));
  EXPECT_EQ(other_left, 0u);
  EXPECT_GT(test::quantile(before, 0.9), 5.0);
  EXPECT_LT(test::quantile(after, 0.9), 0.5);
}

TEST(OwnSheet, NothingIsCutOnOneSurface) {
  // A few cuts are right: 1-5 spacings from a box edge the ball holds only 2 or 3 points of the
  // other face, spread down it, and where they leave a gap they are left out; on a rod 6 spacings
  // across, its far side.
  struct Case {
    const char* name;
    Cloud cloud;
    double most;  // fraction of the rows cut, at most
  };
  std::vector<Case> cases;
  cases.push_back({"plane", sample::sample_plane(20, 20, sampled(40000, 1)), 0});
  cases.push_back({"noisy plane (0.3 spacings)", sample::sample_plane(20, 20, sampled(40000, 2, 0.03)), 0});
  cases.push_back({"sphere", sample::sample_sphere(5, sampled(40000, 3)), 0});
  cases.push_back({"thin cylinder (radius 3 spacings)", sample::sample_cylinder(0.5, 300, sampled(7500, 4)), 0.006});
  cases.push_back({"thick box (edges of 90 degrees)", sample::sample_box(Vec3d(20, 15, 10), sampled(40000, 5)), 0.006});
  for (const Case& c : cases) {
    const Indexed shape(c.cloud);
    const Sheets s(shape);
    SCOPED_TRACE(::testing::Message() << c.name << ": spacing " << median_spacing(*shape.tree) << ", " << s.cut
                                      << " rows cut");
    // Measured: none on the plane, the noisy plane and the sphere; 29 of 7500 on the cylinder,
    // 135 of 40000 on the box.
    EXPECT_LE(static_cast<double>(s.cut), c.most * static_cast<double>(shape.cloud.size()));
  }
}

TEST(OwnSheet, CurvatureOfAThinPlateKeepsItsFacesFlat) {
  // Through estimate_curvature: the faces of the 5-spacing plate read flat and their normals point
  // out on both faces; with the paper's neighbourhoods (own_sheet off) they do not.
  const Vec3d size(40, 30, 1);
  const Indexed plate(sample::sample_box(size, sampled(15000, 4, 0, /*normals=*/true)));
  for (bool own : {true, false}) {
    CurvatureOptions o;
    o.own_sheet = own;
    const CurvatureField f = estimate_curvature(plate.cloud, *plate.tree, o);
    std::size_t faces = 0, outward = 0;
    std::vector<double> bend;  // |k1| x spacing on the faces
    const double spacing = median_spacing(*plate.tree);
    for (std::size_t i = 0; i < plate.cloud.size(); ++i) {
      const Vec3d p = plate.cloud.origin + plate.cloud.points[i].cast<double>();
      if (std::abs(std::abs(p.z()) - size.z() / 2) > 1e-3) continue;
      if (std::abs(p.x()) > size.x() / 2 - 3 || std::abs(p.y()) > size.y() / 2 - 3) continue;
      ++faces;
      outward += f.normals[i].dot(plate.cloud.normals[i]) > 0;
      if (std::isfinite(f.k1[i])) bend.push_back(std::max(std::abs(f.k1[i]), std::abs(f.k2[i])) * spacing);
    }
    SCOPED_TRACE(::testing::Message() << (own ? "own sheet" : "all neighbours") << ": " << outward << " of " << faces
                                      << " outward, bend p90 " << test::quantile(bend, 0.9) << ", "
                                      << f.sheet_cuts << " rows cut");
    if (own) {
      // Measured: all outward, bend p90 0.000 (0.02 is the automatic threshold's floor).
      EXPECT_GE(static_cast<double>(outward), 0.999 * static_cast<double>(faces));
      EXPECT_LT(test::quantile(bend, 0.9), 0.005);
    } else {
      EXPECT_GT(test::quantile(bend, 0.9), 0.02);  // the faces read as bent as a crease
    }
  }
}

TEST(OwnSheet, SameRowsForAnyThreadCount) {
#ifdef _OPENMP
  const Indexed plate(sample::sample_box(Vec3d(40, 30, 1), sampled(15000, 8)));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const Sheets one(plate);
  omp_set_num_threads(std::max(2, threads));
  const Sheets many(plate);
  omp_set_num_threads(threads);
  EXPECT_GT(one.cut, 0u);
  EXPECT_EQ(one.cut, many.cut);
  EXPECT_EQ(one.neighbours.indices, many.neighbours.indices);
  EXPECT_EQ(one.neighbours.own, many.neighbours.own);
  for (std::size_t i = 0; i < one.after.size(); ++i) ASSERT_EQ(one.after[i], many.after[i]) << i;
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

TEST(OwnSheet, RefusesArraysOfDifferentSizes) {
  const Indexed plane(sample::sample_plane(10, 10, sampled(2000, 1)));
  NeighbourIndices nb = find_neighbours(*plane.tree, 30);
  std::vector<Vec3f> normals(10, Vec3f::UnitZ());
  EXPECT_NE(test::error_of([&] { keep_own_sheet(plane.cloud.points, normals, nb); }).find("keep_own_sheet"),
            std::string::npos);
}

}  // namespace
}  // namespace cloudcurves
