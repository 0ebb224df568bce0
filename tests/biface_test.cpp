// The thin biface (make_biface): its size, its scars, the sharp outline and shallow aretes, exact
// ridges, exact area-uniform samples, determinism. Seeds 1-3; each biface takes about 1 s.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/sample/biface.h>
#include <cloudcurves/sample/stone_tool.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

using namespace cloudcurves;
using namespace cloudcurves::sample;

namespace {

const StoneTool& biface(std::uint64_t seed) {
  static std::map<std::uint64_t, StoneTool> cache;
  auto it = cache.find(seed);
  if (it == cache.end()) it = cache.emplace(seed, make_biface(seed)).first;
  return it->second;
}

const std::vector<StoneRidge>& ridges(std::uint64_t seed) {
  static std::map<std::uint64_t, std::vector<StoneRidge>> cache;
  auto it = cache.find(seed);
  if (it == cache.end()) it = cache.emplace(seed, stone_ridges(biface(seed), 0.5)).first;
  return it->second;
}

SampleOptions opts(std::size_t n, std::uint64_t seed) {
  SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.normals = true;
  return o;
}

bool is_face_scar(const StoneTool& t, int primitive) {
  return primitive >= 0 && !t.scars[static_cast<std::size_t>(primitive)].margin;
}

double fraction_within(const std::vector<double>& v, double lo, double hi) {
  std::size_t in = 0;
  for (double x : v) in += x >= lo && x <= hi;
  return v.empty() ? 0.0 : static_cast<double>(in) / static_cast<double>(v.size());
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(Biface, BadArgumentsThrowNamingTheFunction) {
  for (int bad : {0, 81}) {
    try {
      make_biface(1, bad);
      ADD_FAILURE() << "make_biface accepted scars_per_face=" << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("make_biface: scars_per_face=" + std::to_string(bad)), std::string::npos)
          << e.what();
    }
  }
}

TEST(Biface, ThinAbout100By61By12) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StoneTool& t = biface(seed);
    const Box3d blank = t.blank_box();
    EXPECT_NEAR(blank.extent().x(), 106, 1e-9);
    EXPECT_NEAR(blank.extent().y(), 68, 1e-6);
    EXPECT_NEAR(blank.extent().z(), 12.5, 1e-6);
    const StoneSamples s = sample_stone_tool_with_exact(t, opts(200000, seed));
    Vec3d lo = s.exact.front(), hi = lo;
    for (const Vec3d& p : s.exact) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Vec3d size = hi - lo;
    EXPECT_GT(size.x(), 97);
    EXPECT_LT(size.x(), 103);
    EXPECT_GT(size.y(), 59);
    EXPECT_LT(size.y(), 64);
    EXPECT_GT(size.z(), 11);
    EXPECT_LT(size.z(), 13);
    EXPECT_NEAR(size.z() / size.y(), 0.2, 0.03) << size.transpose();
    // Thinned but not cut through: at least half the blank's thickness through the middle.
    for (double x : {-30.0, 0.0, 30.0}) {
      const double top = t.blank.face_height(x, 0);
      int in = 0;
      const int m = 2000;
      for (int k = 0; k < m; ++k) in += t.inside(Vec3d(x, 0, -top + 2 * top * (k + 0.5) / m));
      EXPECT_GE(in, m / 2) << "x=" << x;
    }
  }
}

TEST(Biface, AboutFiftyFiveScarsOnEachFace) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StoneTool& t = biface(seed);
    EXPECT_GE(t.scars.size(), 95u);
    EXPECT_LE(t.scars.size(), 120u);
    std::map<int, int> margin, face;
    for (const StoneScar& s : t.scars) {
      (s.margin ? margin : face)[s.face]++;
      EXPECT_GE(s.visible_area, 3.75);  // a repair scar is kept down to a quarter of 15 mm^2
      EXPECT_LT(s.cap_cos, 1);
    }
    for (int f : {1, -1}) {
      EXPECT_GE(margin[f] + face[f], 45) << "face " << f;
      EXPECT_LE(margin[f] + face[f], 62) << "face " << f;
      EXPECT_GE(margin[f], 18) << "face " << f;
      EXPECT_GE(face[f], 24) << "face " << f;
    }
  }
}

TEST(Biface, SharpOutlineAllRound) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StoneTool& t = biface(seed);
    std::vector<double> edge_deg;
    double outline = 0;
    std::vector<char> around(180, 0);  // 2-degree sectors of the mid-plane that the outline passes
    for (const StoneRidge& r : ridges(seed)) {
      const bool faces_differ = r.primitive_a >= 0 && t.scars[static_cast<std::size_t>(r.primitive_a)].face !=
                                                          t.scars[static_cast<std::size_t>(r.primitive_b)].face;
      EXPECT_EQ(r.outline, faces_differ);
      if (r.primitive_a == StoneTool::kBlank) {
        // Scar rims on cortex are all shallow: no cortex reaches the edge.
        for (double d : r.dihedral_deg) EXPECT_LT(d, 50);
      }
      if (!r.outline) continue;
      outline += r.length();
      for (std::size_t k = 0; k < r.points.size(); ++k) {
        edge_deg.push_back(180 - r.dihedral_deg[k]);
        const Vec3d& p = r.points[k];
        EXPECT_LT(std::abs(p.z()), 2.0);  // near the mid-plane
        const double a = std::atan2(p.y() / t.blank.b, p.x() / t.blank.a);
        around[static_cast<std::size_t>(std::clamp(static_cast<int>((a + M_PI) / (2 * M_PI) * 180), 0, 179))] = 1;
      }
    }
    EXPECT_EQ(std::count(around.begin(), around.end(), 1), 180);
    EXPECT_GT(outline, 245);  // about the perimeter of a 100 x 61 oval
    EXPECT_LT(outline, 275);
    ASSERT_FALSE(edge_deg.empty());
    EXPECT_GE(fraction_within(edge_deg, 40, 80), 0.98);
    EXPECT_GT(*std::min_element(edge_deg.begin(), edge_deg.end()), 25);  // a face scar near the tip
    EXPECT_LT(*std::max_element(edge_deg.begin(), edge_deg.end()), 85);
    // The blank's rounded margin is gone everywhere.
    for (int k = 0; k < 1000; ++k) {
      const double phi = 2 * M_PI * k / 1000;
      const Vec3d m = t.blank.point(Vec3d(std::cos(phi), std::sin(phi), 0));
      EXPECT_FALSE(t.inside(m - 1e-6 * m)) << phi;
    }
  }
}

TEST(Biface, AretesBetweenFaceScarsAreShallow) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const StoneTool& t = biface(seed);
    std::vector<double> dihedral;
    for (const StoneRidge& r : ridges(seed))
      if (is_face_scar(t, r.primitive_a) && is_face_scar(t, r.primitive_b))
        dihedral.insert(dihedral.end(), r.dihedral_deg.begin(), r.dihedral_deg.end());
    ASSERT_GT(dihedral.size(), 1000u);  // about 1 m of aretes at 0.5 mm
    EXPECT_GE(fraction_within(dihedral, 10, 30), 0.9);
    EXPECT_GT(median(dihedral), 15);
    EXPECT_LT(median(dihedral), 25);
  }
}

TEST(Biface, RidgesLieExactlyOnBothPrimitivesOfTheSurface) {
  const StoneTool& t = biface(1);
  const double step = 0.5;
  ASSERT_GT(ridges(1).size(), 200u);
  for (const StoneRidge& r : ridges(1)) {
    ASSERT_GE(r.points.size(), 2u);
    EXPECT_LT(r.primitive_a, r.primitive_b);
    ASSERT_EQ(r.dihedral_deg.size(), r.points.size());
    if (r.closed) {
      EXPECT_EQ(r.points.front(), r.points.back());
    }
    for (std::size_t k = 0; k < r.points.size(); ++k) {
      const Vec3d& p = r.points[k];
      EXPECT_LT(std::abs(t.residual(r.primitive_a, p)), 1e-9);
      EXPECT_LT(std::abs(t.residual(r.primitive_b, p)), 1e-9);
      EXPECT_LT(std::abs(t.implicit(p)), 1e-9);
      for (std::size_t j = 0; j < t.scars.size(); ++j)
        if (static_cast<int>(j) != r.primitive_a && static_cast<int>(j) != r.primitive_b) {
          ASSERT_GT((p - t.scars[j].centre).norm(), t.scars[j].radius - 1e-9) << "inside ball " << j;
        }
      if (k) {
        EXPECT_LE((p - r.points[k - 1]).norm(), step * (1 + 1e-6));
      }
    }
  }
}

TEST(Biface, SamplesLieExactlyOnTheSurfaceUniformlyByArea) {
  const StoneTool& t = biface(1);
  const std::size_t n = 200000;
  const StoneSamples s = sample_stone_tool_with_exact(t, opts(n, 5));
  ASSERT_EQ(s.exact.size(), n);
  const ScalarField* prim = s.cloud.field("primitive");
  ASSERT_NE(prim, nullptr);
  std::vector<std::size_t> per(t.scars.size() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d& p = s.exact[i];
    const int pr = static_cast<int>(prim->values[i]);
    ASSERT_LT(std::abs(t.implicit(p)), 1e-9) << i;
    ASSERT_LT(std::abs(t.residual(pr, p)), 1e-9) << i;
    EXPECT_EQ(s.cloud.points[i], p.cast<float>());
    ++per[static_cast<std::size_t>(pr + 1)];
  }
  // Counts follow the areas: each scar within 5 sd of binomial and Monte Carlo (visible_area, 30,000
  // draws on its cap) error; the faces' totals within 1%.
  const double cortex = t.cortex_area();
  double total = cortex;
  for (const StoneScar& sc : t.scars) total += sc.visible_area;
  std::map<int, double> face_area, face_count;
  for (std::size_t k = 0; k < t.scars.size(); ++k) {
    const StoneScar& sc = t.scars[k];
    const double f = sc.visible_area / total;
    const double cap = 2 * M_PI * sc.radius * sc.radius * (1 - sc.cap_cos), hit = sc.visible_area / cap;
    const double mc = n * f * std::sqrt((1 - hit) / (hit * 30000));
    EXPECT_NEAR(static_cast<double>(per[k + 1]), n * f, 5 * std::sqrt(n * f * (1 - f) + mc * mc)) << "scar " << k;
    face_area[sc.face] += sc.visible_area;
    face_count[sc.face] += static_cast<double>(per[k + 1]);
  }
  for (int f : {1, -1}) EXPECT_NEAR(face_count[f] / n, face_area[f] / total, 0.01 * face_area[f] / total) << "face " << f;
  const double fc = cortex / total;
  EXPECT_NEAR(static_cast<double>(per[0]), n * fc, 5 * std::sqrt(n * fc * (1 - fc)) + 0.002 * n);
}

TEST(Biface, DeterministicInTheSeedOnAnyThreadCount) {
  const StoneTool again = make_biface(2);
  const StoneTool& b = biface(2);
  ASSERT_EQ(again.scars.size(), b.scars.size());
  for (std::size_t i = 0; i < b.scars.size(); ++i) {
    EXPECT_EQ(again.scars[i].centre, b.scars[i].centre);
    EXPECT_EQ(again.scars[i].radius, b.scars[i].radius);
    EXPECT_EQ(again.scars[i].visible_area, b.scars[i].visible_area);
  }
  EXPECT_NE(biface(3).scars.front().centre, b.scars.front().centre);
  const int saved = thread_count();
  set_thread_count(1);
  const Cloud one = sample_stone_tool(b, opts(20000, 3));
  const std::vector<StoneRidge> ridges_one = stone_ridges(b, 0.5);
  set_thread_count(2);
  const Cloud two = sample_stone_tool(b, opts(20000, 3));
  set_thread_count(saved);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.points.data(), two.points.data(), one.size() * sizeof(Vec3f)), 0);
  EXPECT_EQ(std::memcmp(one.normals.data(), two.normals.data(), one.size() * sizeof(Vec3f)), 0);
  const std::vector<StoneRidge>& ridges_two = ridges(2);
  ASSERT_EQ(ridges_one.size(), ridges_two.size());
  for (std::size_t i = 0; i < ridges_one.size(); ++i) EXPECT_EQ(ridges_one[i].points, ridges_two[i].points);
}
