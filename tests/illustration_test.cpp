// Illustrations: the SVG read back with a small XML checker; outlines of
// sampled shapes against their exact areas and extents; visibility on both faces and on the rim;
// the scale bar; stroke widths per line kind in both styles; the embedded PNG decoded with zlib;
// alignment under rigid motions; degenerate inputs.
#include <cloudcurves/core/error.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/export/illustration.h>
#include "support/analytic.h"
#include <cloudcurves/sample/shoe_last.h>
#include <cloudcurves/sample/shoe_last_style.h>
#include <cloudcurves/sample/stone_tool.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "export/illustration_internal.h"
#include "export/svg_support.h"
#include "support/random_cloud.h"
#include "support/stone_lines.h"
#include "support/temp_dir.h"

using namespace cloudcurves;
using Vec2d = Eigen::Vector2d;

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

namespace {

// ---- a small XML reader: elements, attributes, text, comments, the five entities ----

struct Node {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::vector<Node> children;
  std::string text;
  std::string attr(const std::string& key) const {
    auto it = attrs.find(key);
    return it == attrs.end() ? std::string() : it->second;
  }
};

class XmlReader {
 public:
  explicit XmlReader(const std::string& s) : s_(s) {}
  Node document() {
    skip_space();
    if (s_.compare(pos_, 5, "<?xml") == 0) {
      const auto end = s_.find("?>", pos_);
      if (end == std::string::npos) fail("unterminated prolog");
      pos_ = end + 2;
    }
    skip_misc();
    Node root = element();
    skip_misc();
    if (pos_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("XML error at byte " + std::to_string(pos_) + ": " + why);
  }
  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void skip_misc() {
    for (;;) {
      skip_space();
      if (s_.compare(pos_, 4, "<!--") != 0) return;
      const auto end = s_.find("-->", pos_);
      if (end == std::string::npos) fail("unterminated comment");
      pos_ = end + 3;
    }
  }
  std::string name() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_' ||
                                s_[pos_] == ':' || s_[pos_] == '-' || s_[pos_] == '.'))
      ++pos_;
    if (pos_ == start || std::isdigit(static_cast<unsigned char>(s_[start]))) fail("bad name");
    return s_.substr(start, pos_ - start);
  }
  // Decodes entities; a raw '<' or a bare '&' is an error.
  std::string decode(const std::string& raw) const {
    std::string out;
    for (std::size_t k = 0; k < raw.size(); ++k) {
      if (raw[k] == '<') fail("'<' in text or attribute");
      if (raw[k] != '&') {
        out += raw[k];
        continue;
      }
      const auto semi = raw.find(';', k);
      if (semi == std::string::npos) fail("bare '&'");
      const std::string entity = raw.substr(k + 1, semi - k - 1);
      static const std::map<std::string, char> known = {{"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
      if (known.count(entity)) out += known.at(entity);
      else fail("unknown entity &" + entity + ";");
      k = semi;
    }
    return out;
  }
  Node element() {
    if (pos_ >= s_.size() || s_[pos_] != '<') fail("expected '<'");
    ++pos_;
    Node node;
    node.name = name();
    for (;;) {
      const std::size_t before = pos_;
      skip_space();
      if (pos_ >= s_.size()) fail("unterminated tag");
      if (s_.compare(pos_, 2, "/>") == 0) {
        pos_ += 2;
        return node;
      }
      if (s_[pos_] == '>') {
        ++pos_;
        break;
      }
      if (pos_ == before) fail("attributes must be separated by space");
      const std::string key = name();
      skip_space();
      if (pos_ >= s_.size() || s_[pos_] != '=') fail("expected '=' after " + key);
      ++pos_;
      skip_space();
      const char quote = pos_ < s_.size() ? s_[pos_] : 0;
      if (quote != '"' && quote != '\'') fail("unquoted value of " + key);
      const auto end = s_.find(quote, pos_ + 1);
      if (end == std::string::npos) fail("unterminated value of " + key);
      if (node.attrs.count(key)) fail("duplicate attribute " + key);
      node.attrs[key] = decode(s_.substr(pos_ + 1, end - pos_ - 1));
      pos_ = end + 1;
    }
    for (;;) {  // content
      const auto lt = s_.find('<', pos_);
      if (lt == std::string::npos) fail("unterminated element " + node.name);
      node.text += decode(s_.substr(pos_, lt - pos_));
      pos_ = lt;
      if (s_.compare(pos_, 4, "<!--") == 0) {
        skip_misc();
        continue;
      }
      if (s_.compare(pos_, 2, "</") == 0) {
        pos_ += 2;
        if (name() != node.name) fail("mismatched end tag for " + node.name);
        skip_space();
        if (pos_ >= s_.size() || s_[pos_] != '>') fail("expected '>'");
        ++pos_;
        return node;
      }
      node.children.push_back(element());
    }
  }
  const std::string& s_;
  std::size_t pos_ = 0;
};

Node parse(const std::string& svg) { return XmlReader(svg).document(); }

void visit(const Node& n, const std::function<void(const Node&, const Node* parent)>& f, const Node* parent = nullptr) {
  f(n, parent);
  for (const Node& c : n.children) visit(c, f, &n);
}

const Node* find_id(const Node& root, const std::string& id) {
  const Node* found = nullptr;
  visit(root, [&](const Node& n, const Node*) {
    if (n.attr("id") == id) found = &n;
  });
  return found;
}

// Subpaths of an "M x y L x y ... Z" path (the only commands the writer uses).
struct SubPath {
  std::vector<Vec2d> points;
  bool closed = false;
};
std::vector<SubPath> parse_path(const std::string& d) {
  std::vector<SubPath> out;
  std::size_t k = 0;
  while (k < d.size()) {
    const char c = d[k];
    if (c == 'Z') {
      if (out.empty()) throw std::runtime_error("Z before M");
      out.back().closed = true;
      ++k;
      continue;
    }
    if (c != 'M' && c != 'L') throw std::runtime_error(std::string("unexpected path command ") + c);
    if (c == 'M') out.emplace_back();
    if (out.empty()) throw std::runtime_error("L before M");
    ++k;
    char* end = nullptr;
    const double x = std::strtod(d.c_str() + k, &end);
    const double y = std::strtod(end, &end);
    if (end == d.c_str() + k) throw std::runtime_error("number expected in path");
    k = static_cast<std::size_t>(end - d.c_str());
    out.back().points.emplace_back(x, y);
  }
  return out;
}

double area(const std::vector<Vec2d>& loop) {  // signed, in the SVG's y-down frame
  double a = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec2d& p = loop[i];
    const Vec2d& q = loop[(i + 1) % loop.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2;
}

struct Outline {
  std::vector<SubPath> loops;
  Vec2d lo = Vec2d::Constant(1e300), hi = Vec2d::Constant(-1e300);
  double net_area = 0;  // |outer| - |holes|, print mm^2
};
Outline outline_of(const Node& root, const std::string& view) {
  Outline o;
  const Node* path = find_id(root, view + "-outline");
  if (!path) return o;
  o.loops = parse_path(path->attr("d"));
  double largest = 0;
  for (const SubPath& l : o.loops) largest = std::max(largest, std::abs(area(l.points)));
  for (const SubPath& l : o.loops) {
    // The writer emits outer loops counter-clockwise in view space (y up), which is clockwise in
    // the SVG's y-down frame: negative here; holes the other way.
    o.net_area += -area(l.points);
    for (const Vec2d& p : l.points) {
      o.lo = o.lo.cwiseMin(p);
      o.hi = o.hi.cwiseMax(p);
    }
  }
  return o;
}

// Points of a line's path in a view, all runs together.
std::vector<Vec2d> line_points(const Node& root, const std::string& view, std::size_t line) {
  std::vector<Vec2d> pts;
  const Node* path = find_id(root, view + "-line" + std::to_string(line));
  if (!path) return pts;
  for (const SubPath& s : parse_path(path->attr("d"))) pts.insert(pts.end(), s.points.begin(), s.points.end());
  return pts;
}

// The group (class attribute) a line's path sits in.
const Node* group_of(const Node& root, const std::string& id) {
  const Node* group = nullptr;
  visit(root, [&](const Node& n, const Node* parent) {
    if (n.attr("id") == id) group = parent;
  });
  return group;
}

double number(const std::string& s) { return std::stod(s); }

// Uniform samples of a planar region z = 0 given by `inside` within the box [-r, r]^2.
Cloud planar(std::size_t n, double r, const std::function<bool(double, double)>& inside, std::uint64_t seed = 7) {
  test::Rng rng(seed);
  Cloud c;
  while (c.size() < n) {
    const double x = rng.uniform(-r, r), y = rng.uniform(-r, r);
    if (inside(x, y)) c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.f);
  }
  return c;
}

FeatureLine line_of(std::vector<Vec3d> pts, FeatureType type = FeatureType::ridge, bool sharp = false) {
  FeatureLine l;
  l.type = type;
  l.sharp = sharp;
  l.polyline = std::move(pts);
  return l;
}

std::vector<Vec3d> circle(double radius, double z, int n = 200) {
  std::vector<Vec3d> pts;
  for (int k = 0; k <= n; ++k) {
    const double t = 2 * M_PI * k / n;
    pts.emplace_back(radius * std::cos(t), radius * std::sin(t), z);
  }
  return pts;
}

IllustrationOptions unaligned() {
  IllustrationOptions o;
  o.align = false;
  return o;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST(IllustrationSvg, StoneToolIsWellFormedAndToScale) {
  const sample::StoneTool tool = sample::make_stone_tool(1);
  sample::SampleOptions so;
  so.points = 40000;
  const Cloud cloud = sample::sample_stone_tool(tool, so);
  const auto lines = test::stone_feature_lines(tool);
  IllustrationOptions o;
  o.title = "biface <1> & \"friends\"";
  const Illustration ill = draw_illustration(cloud, lines, o);
  Node root;
  ASSERT_NO_THROW(root = parse(ill.svg));
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attr("xmlns"), "http://www.w3.org/2000/svg");
  // Physical size in mm equals the viewBox in user units (1 unit = 1 mm).
  const std::string w = root.attr("width"), h = root.attr("height");
  ASSERT_EQ(w.substr(w.size() - 2), "mm");
  ASSERT_EQ(h.substr(h.size() - 2), "mm");
  EXPECT_EQ(root.attr("viewBox"), "0 0 " + w.substr(0, w.size() - 2) + " " + h.substr(0, h.size() - 2));
  EXPECT_NEAR(number(w), ill.report.page_width_mm, 0.01);
  bool titled = false;
  for (const Node& c : root.children)
    if (c.name == "title") titled = c.text == o.title;
  EXPECT_TRUE(titled);
  ASSERT_NE(find_id(root, "front"), nullptr);
  ASSERT_NE(find_id(root, "back"), nullptr);
  ASSERT_NE(find_id(root, "scale-bar"), nullptr);
  // The tool is about 111-117 x 61-66 mm (make_stone_tool), drawn 1:1 and upright (tip up: the
  // long axis vertical).
  for (const char* view : {"front", "back"}) {
    const Outline out = outline_of(root, view);
    ASSERT_EQ(out.loops.size(), 1u) << view;
    EXPECT_GT(out.hi.y() - out.lo.y(), 110) << view;
    EXPECT_LT(out.hi.y() - out.lo.y(), 118) << view;
    EXPECT_GT(out.hi.x() - out.lo.x(), 60) << view;
    EXPECT_LT(out.hi.x() - out.lo.x(), 67) << view;
  }
  EXPECT_GT(ill.report.up.x(), 0.99);  // the tip (+x) up
  EXPECT_GT(std::abs(ill.report.toward.z()), 0.99);
  // Views side by side: the back's outline starts right of the front's, gap_mm apart.
  EXPECT_NEAR(outline_of(root, "back").lo.x() - outline_of(root, "front").hi.x(), o.gap_mm, 0.05);
  // Lines are drawn in both views, and the count matches the report.
  EXPECT_GT(ill.report.views[0].lines_drawn, 20u);
  EXPECT_GT(ill.report.views[1].lines_drawn, 20u);
  std::size_t paths = 0;
  visit(root, [&](const Node& n, const Node*) {
    if (n.name == "path" && n.attr("id").rfind("front-line", 0) == 0) ++paths;
  });
  EXPECT_EQ(paths, ill.report.views[0].lines_drawn);
  EXPECT_EQ(ill.report.views[0].name, "front");
}

TEST(IllustrationSvg, DeterministicAndAtomicWrite) {
  const Cloud cloud = sample::sample_sphere(10, {20000, 3});
  const std::vector<FeatureLine> lines = {line_of(circle(7.07, 7.07))};
  const std::string a = illustration_svg(cloud, lines);
  EXPECT_EQ(a, illustration_svg(cloud, lines));
  test::TempDir dir;
  const IllustrationReport report = write_illustration(dir.path("x.svg"), cloud, lines);
  EXPECT_EQ(test::read_text(dir.path("x.svg")), a);
  EXPECT_GT(report.seconds, 0);
  IllustrationOptions bad;
  bad.scale = 0;
  EXPECT_THROW(write_illustration(dir.path("y.svg"), cloud, lines, bad), Error);
  EXPECT_EQ(dir.file_count(), 1u);  // nothing left behind by the failure
}

// ---- outlines against exact answers ----

TEST(IllustrationOutline, DiscHasItsAreaAndExtent) {
  const double r = 20;
  const Cloud disc = planar(40000, r, [&](double x, double y) { return x * x + y * y <= r * r; });
  for (const bool align : {false, true}) {
    IllustrationOptions o;
    o.align = align;
    const Node root = parse(illustration_svg(disc, {}, o));
    const Outline out = outline_of(root, "front");
    ASSERT_EQ(out.loops.size(), 1u);
    EXPECT_NEAR(out.net_area, M_PI * r * r, 0.015 * M_PI * r * r) << "align " << align;
    EXPECT_NEAR(out.hi.x() - out.lo.x(), 2 * r, 0.02 * 2 * r);
    EXPECT_NEAR(out.hi.y() - out.lo.y(), 2 * r, 0.02 * 2 * r);
  }
}

TEST(IllustrationOutline, TiltedEllipseIsDrawnUprightAtItsSize) {
  const double a = 30, b = 10;
  Cloud ellipse = planar(40000, a, [&](double x, double y) { return (x * x) / (a * a) + (y * y) / (b * b) <= 1; });
  // An arbitrary pose: the aligned drawing must not depend on it.
  const Eigen::Matrix3f rot =
      (Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()) * Eigen::AngleAxisf(1.1f, Eigen::Vector3f::UnitZ()))
          .toRotationMatrix();
  for (Vec3f& p : ellipse.points) p = rot * p + Vec3f(5, -3, 12);
  IllustrationOptions o;
  o.scale = 2;  // drawn 2:1: everything on the page doubles
  const Node root = parse(illustration_svg(ellipse, {}, o));
  const Outline out = outline_of(root, "front");
  ASSERT_EQ(out.loops.size(), 1u);
  EXPECT_NEAR(out.net_area / 4, M_PI * a * b, 0.015 * M_PI * a * b);
  EXPECT_NEAR((out.hi.y() - out.lo.y()) / 2, 2 * a, 0.015 * 2 * a);  // long axis vertical
  EXPECT_NEAR((out.hi.x() - out.lo.x()) / 2, 2 * b, 0.03 * 2 * b);
}

TEST(IllustrationOutline, BoxFacesAndProfiles) {
  const Cloud box = sample::sample_box(Vec3d(40, 20, 10), {60000, 5});
  IllustrationOptions o = unaligned();
  o.views = {"front", "left", "right", "back"};
  const Node root = parse(illustration_svg(box, {}, o));
  for (const char* view : {"front", "back"}) {
    const Outline out = outline_of(root, view);
    ASSERT_EQ(out.loops.size(), 1u);
    EXPECT_NEAR(out.hi.x() - out.lo.x(), 40, 0.4) << view;
    EXPECT_NEAR(out.hi.y() - out.lo.y(), 20, 0.4) << view;
    EXPECT_NEAR(out.net_area, 800, 0.02 * 800) << view;
  }
  for (const char* view : {"left", "right"}) {  // the 10 x 20 side
    const Outline out = outline_of(root, view);
    ASSERT_EQ(out.loops.size(), 1u);
    EXPECT_NEAR(out.hi.x() - out.lo.x(), 10, 0.4) << view;
    EXPECT_NEAR(out.hi.y() - out.lo.y(), 20, 0.4) << view;
    EXPECT_NEAR(out.net_area, 200, 0.03 * 200) << view;
  }
}

TEST(IllustrationOutline, HolesAndSeveralParts) {
  // An annulus: one outer loop and one hole, net area pi (R^2 - r^2).
  const double R = 20, r = 8;
  const Cloud ring = planar(50000, R, [&](double x, double y) {
    const double d2 = x * x + y * y;
    return d2 <= R * R && d2 >= r * r;
  });
  const Outline annulus = outline_of(parse(illustration_svg(ring, {}, unaligned())), "front");
  ASSERT_EQ(annulus.loops.size(), 2u);
  EXPECT_NEAR(annulus.net_area, M_PI * (R * R - r * r), 0.02 * M_PI * (R * R - r * r));
  // Two separate discs: two outer loops.
  const Cloud two = planar(40000, 20, [](double x, double y) {
    return (x + 10) * (x + 10) + y * y <= 36 || (x - 10) * (x - 10) + y * y <= 36;
  });
  const Outline pair = outline_of(parse(illustration_svg(two, {}, unaligned())), "front");
  ASSERT_EQ(pair.loops.size(), 2u);
  EXPECT_NEAR(pair.net_area, 2 * M_PI * 36, 0.03 * 2 * M_PI * 36);
  // A hole of about one spacing closes; three stray points far off do not make loops or widen
  // the view.
  Cloud pinhole = planar(40000, 20, [](double x, double y) {
    const double d2 = x * x + y * y;
    return d2 <= 400 && d2 >= 0.01;
  });
  pinhole.points.emplace_back(60.f, 0.f, 0.f);
  pinhole.points.emplace_back(60.1f, 0.f, 0.f);
  pinhole.points.emplace_back(0.f, 70.f, 0.f);
  const Outline closed = outline_of(parse(illustration_svg(pinhole, {}, unaligned())), "front");
  ASSERT_EQ(closed.loops.size(), 1u);
  EXPECT_NEAR(closed.hi.x() - closed.lo.x(), 40, 0.8);
}

// ---- visibility ----

TEST(IllustrationVisibility, FrontFaceLinesInTheFrontViewOnly) {
  const double R = 10;
  const Cloud sphere = sample::sample_sphere(R, {40000, 11});
  const double z = R / std::sqrt(2.0);
  const std::vector<FeatureLine> lines = {line_of(circle(z, z)),    // on the +z cap: faces the front viewer
                                          line_of(circle(z, -z)),   // on the -z cap
                                          line_of(circle(R, 0))};   // the equator: the rim
  IllustrationOptions o = unaligned();  // front looks down -z
  o.rim_merge_mm = 0;
  const Illustration ill = draw_illustration(sphere, lines, o);
  const Node root = parse(ill.svg);
  EXPECT_FALSE(line_points(root, "front", 0).empty());
  EXPECT_TRUE(line_points(root, "front", 1).empty());
  EXPECT_TRUE(line_points(root, "back", 0).empty());
  EXPECT_FALSE(line_points(root, "back", 1).empty());
  // The rim belongs to both views, whole (one run each).
  EXPECT_FALSE(line_points(root, "front", 2).empty());
  EXPECT_FALSE(line_points(root, "back", 2).empty());
  EXPECT_EQ(ill.report.views[0].runs, 2u);
  // In the lithic style's default the rim is left to the outline.
  const Node merged = parse(illustration_svg(sphere, lines, unaligned()));
  EXPECT_TRUE(line_points(merged, "front", 2).empty());
  EXPECT_FALSE(line_points(merged, "front", 0).empty());
}

TEST(IllustrationVisibility, ALineOverTheRimEndsAtTheRim) {
  const double R = 10;
  const Cloud sphere = sample::sample_sphere(R, {40000, 12});
  // A meridian in the x-z plane from the +z pole over the rim at +x to the -z pole.
  std::vector<Vec3d> meridian;
  for (int k = 0; k <= 90; ++k) {
    const double t = M_PI * k / 90;
    meridian.emplace_back(R * std::sin(t), 0, R * std::cos(t));
  }
  IllustrationOptions o = unaligned();
  o.style = IllustrationStyle::analysis;  // no rim merge
  const Node root = parse(illustration_svg(sphere, {line_of(meridian)}, o));
  const Outline front = outline_of(root, "front");
  const std::vector<Vec2d> run = line_points(root, "front", 0);
  ASSERT_GE(run.size(), 2u);
  const double centre_x = (front.lo.x() + front.hi.x()) / 2;
  double far = -1e300;
  for (const Vec2d& p : run) far = std::max(far, p.x() - centre_x);
  EXPECT_NEAR(far, R, 0.15);  // reaches the rim (refined between samples 2 degrees apart)
  // The back view sees the other half, from the rim on.
  const std::vector<Vec2d> back = line_points(root, "back", 0);
  ASSERT_GE(back.size(), 2u);
}

TEST(IllustrationVisibility, FarFaceDoesNotShowThroughSparseNearFace) {
  // A thin slab (two parallel sheets 2 apart, 100k points): in each cell of 1.5 spacings about
  // half the near sheet's nodes get no point, so a plain z-buffer would show the far sheet's line
  // through them in dashes. The front-layer test must hide it entirely.
  test::Rng rng(5);
  Cloud slab;
  for (int i = 0; i < 100000; ++i)
    slab.points.emplace_back(static_cast<float>(rng.uniform(-20, 20)), static_cast<float>(rng.uniform(-20, 20)),
                             i % 2 ? 1.f : -1.f);
  std::vector<Vec3d> near_line, far_line;
  for (int k = 0; k <= 300; ++k) {
    near_line.emplace_back(-15 + 0.1 * k, 5, 1);
    far_line.emplace_back(-15 + 0.1 * k, -5, -1);
  }
  const Illustration ill = draw_illustration(slab, {line_of(near_line), line_of(far_line)}, unaligned());
  const Node root = parse(ill.svg);
  EXPECT_TRUE(line_points(root, "front", 1).empty());
  EXPECT_TRUE(line_points(root, "back", 0).empty());
  // The near line is one unbroken run in its view.
  ASSERT_FALSE(line_points(root, "front", 0).empty());
  EXPECT_EQ(parse_path(find_id(root, "front-line0")->attr("d")).size(), 1u);
  EXPECT_EQ(parse_path(find_id(root, "back-line1")->attr("d")).size(), 1u);
}

// ---- scale bar ----

TEST(IllustrationScaleBar, RoundLengthsNearAThirdOfTheObject) {
  EXPECT_DOUBLE_EQ(scale_bar_length(116), 50);  // 0.3 x 116 = 34.8: 50 is nearer in ratio than 20
  EXPECT_DOUBLE_EQ(scale_bar_length(100), 20);  // 30: 20 (x1.5) before 50 (x1.67)
  EXPECT_DOUBLE_EQ(scale_bar_length(70), 20);
  EXPECT_DOUBLE_EQ(scale_bar_length(10), 2);
  EXPECT_DOUBLE_EQ(scale_bar_length(3.4), 1);
  EXPECT_NEAR(scale_bar_length(0.05), 0.02, 1e-15);
  EXPECT_DOUBLE_EQ(scale_bar_length(2000), 500);
  for (double length = 0.013; length < 5000; length *= 1.37) {
    const double bar = scale_bar_length(length);
    const double mantissa = bar / std::pow(10.0, std::floor(std::log10(bar) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9)
        << length << " -> " << bar;
    EXPECT_GE(bar / length, 0.3 / 1.6);
    EXPECT_LE(bar / length, 0.3 * 1.6);
  }
  EXPECT_THROW(scale_bar_length(0), Error);
  EXPECT_THROW(scale_bar_length(std::nan("")), Error);
}

TEST(IllustrationScaleBar, DrawnAtItsLengthTimesTheScaleWithTheUnit) {
  const double r = 20;
  const Cloud disc = planar(20000, r, [&](double x, double y) { return x * x + y * y <= r * r; });
  IllustrationOptions o = unaligned();
  o.scale = 2.5;
  o.unit = "cm";
  const Illustration ill = draw_illustration(disc, {}, o);
  EXPECT_DOUBLE_EQ(ill.report.scale_bar, 10);  // 0.3 x 40 = 12
  const Node root = parse(ill.svg);
  const Node* bar = find_id(root, "scale-bar");
  ASSERT_NE(bar, nullptr);
  double lo = 1e300, hi = -1e300;
  int blocks = 0;
  std::string labels;
  visit(*bar, [&](const Node& n, const Node*) {
    if (n.name == "rect") {
      lo = std::min(lo, number(n.attr("x")));
      hi = std::max(hi, number(n.attr("x")) + number(n.attr("width")));
      ++blocks;
    }
    if (n.name == "text") labels += n.text + "|";
  });
  EXPECT_NEAR(hi - lo, 10 * 2.5, 0.02);
  EXPECT_EQ(blocks, 5);
  EXPECT_EQ(labels, "0|10 cm|");
  // The outline is drawn at the same scale.
  const Outline out = outline_of(root, "front");
  EXPECT_NEAR(out.hi.x() - out.lo.x(), 2 * r * 2.5, 0.02 * 2 * r * 2.5);
  o.scale_bar = false;
  EXPECT_EQ(find_id(parse(illustration_svg(disc, {}, o)), "scale-bar"), nullptr);
}

// ---- strokes ----

TEST(IllustrationStrokes, ThickAndThinPerLineKindInBothStyles) {
  const Cloud sphere = sample::sample_sphere(10, {30000, 13});
  // Four lines on the front cap: sharp ridge, ridge, valley, sharp valley.
  std::vector<FeatureLine> lines = {line_of(circle(3, std::sqrt(91.0)), FeatureType::ridge, true),
                                    line_of(circle(5, std::sqrt(75.0)), FeatureType::ridge, false),
                                    line_of(circle(6, 8), FeatureType::valley, false),
                                    line_of(circle(7, std::sqrt(51.0)), FeatureType::valley, true)};
  IllustrationOptions o = unaligned();
  o.thick_mm = 0.7;
  o.thin_mm = 0.25;
  o.views = {"front"};
  struct Expect {
    const char* cls;
    const char* width;
  };
  const Expect lithic[4] = {{"ridges sharp", "0.7"}, {"ridges", "0.25"}, {"valleys", "0.25"}, {"valleys sharp", "0.7"}};
  {
    const Node root = parse(illustration_svg(sphere, lines, o));
    for (int l = 0; l < 4; ++l) {
      const Node* g = group_of(root, "front-line" + std::to_string(l));
      ASSERT_NE(g, nullptr) << l;
      EXPECT_EQ(g->attr("class"), lithic[l].cls) << l;
      EXPECT_EQ(g->attr("stroke-width"), lithic[l].width) << l;
      EXPECT_EQ(g->attr("stroke"), "#000") << l;
      EXPECT_EQ(g->attr("stroke-dasharray"), "") << l;
    }
    const Node* outline = find_id(root, "front-outline");
    ASSERT_NE(outline, nullptr);
    EXPECT_EQ(outline->attr("stroke-width"), "0.7");
    EXPECT_EQ(outline->attr("stroke"), "#000");
    const Node* layer = find_id(root, "front");
    EXPECT_EQ(layer->attr("stroke-linecap"), "round");
    EXPECT_EQ(layer->attr("stroke-linejoin"), "round");
    bool image = false;
    visit(root, [&](const Node& n, const Node*) { image = image || n.name == "image"; });
    EXPECT_FALSE(image);  // black on white only
  }
  {  // dashed thin valleys; no valleys at all
    IllustrationOptions d = o;
    d.valley_dash_mm = 1;
    const Node root = parse(illustration_svg(sphere, lines, d));
    EXPECT_EQ(group_of(root, "front-line2")->attr("stroke-dasharray"), "1 1");
    EXPECT_EQ(group_of(root, "front-line3")->attr("stroke-dasharray"), "");  // sharp: solid
    d.valleys = false;
    const Node none = parse(illustration_svg(sphere, lines, d));
    EXPECT_EQ(find_id(none, "front-line2"), nullptr);
    EXPECT_EQ(find_id(none, "front-line3"), nullptr);
    EXPECT_NE(find_id(none, "front-line0"), nullptr);
  }
  {  // analysis: ridges red, valleys blue, thick when sharp, over an embedded PNG
    IllustrationOptions a = o;
    a.style = IllustrationStyle::analysis;
    const Node root = parse(illustration_svg(sphere, lines, a));
    const char* colour[4] = {"#d62728", "#d62728", "#1f5fc8", "#1f5fc8"};
    for (int l = 0; l < 4; ++l) {
      const Node* g = group_of(root, "front-line" + std::to_string(l));
      ASSERT_NE(g, nullptr);
      EXPECT_EQ(g->attr("stroke"), colour[l]) << l;
      EXPECT_EQ(g->attr("stroke-width"), lithic[l].width) << l;
    }
    int images = 0;
    visit(root, [&](const Node& n, const Node*) {
      if (n.name != "image") return;
      ++images;
      EXPECT_EQ(n.attr("xlink:href").rfind("data:image/png;base64,", 0), 0u);
    });
    EXPECT_EQ(images, 1);
  }
}

// ---- the PNG encoder, decoded with zlib ----

namespace {

std::vector<std::uint8_t> decode_png_grey(const std::string& png, int& width, int& height) {
  if (png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) throw std::runtime_error("no PNG signature");
  auto u32 = [&](std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<std::uint8_t>(png[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<std::uint8_t>(png[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<std::uint8_t>(png[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<std::uint8_t>(png[at + 3]));
  };
  std::string idat;
  bool ended = false;
  for (std::size_t pos = 8; pos + 12 <= png.size();) {
    const std::uint32_t len = u32(pos);
    const std::string type = png.substr(pos + 4, 4);
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + pos + 4), len + 4);
    if (crc != u32(pos + 8 + len)) throw std::runtime_error("bad CRC in " + type);
    if (type == "IHDR") {
      width = static_cast<int>(u32(pos + 8));
      height = static_cast<int>(u32(pos + 12));
      if (png[pos + 16] != 8 || png[pos + 17] != 0) throw std::runtime_error("not 8-bit grey");
    }
    if (type == "IDAT") idat += png.substr(pos + 8, len);
    if (type == "IEND") ended = true;
    pos += 12 + len;
  }
  if (!ended) throw std::runtime_error("no IEND");
  std::string raw(static_cast<std::size_t>(width + 1) * height, '\0');
  uLongf size = raw.size();
  if (uncompress(reinterpret_cast<Bytef*>(&raw[0]), &size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK ||
      size != raw.size())
    throw std::runtime_error("bad deflate stream");
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    const int filter = static_cast<std::uint8_t>(raw[static_cast<std::size_t>(y) * (width + 1)]);
    for (int x = 0; x < width; ++x) {
      const int v = static_cast<std::uint8_t>(raw[static_cast<std::size_t>(y) * (width + 1) + 1 + x]);
      const int a = x > 0 ? px[y * width + x - 1] : 0, b = y > 0 ? px[(y - 1) * width + x] : 0,
                c = x > 0 && y > 0 ? px[(y - 1) * width + x - 1] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      if (filter == 2) pred = b;
      if (filter == 3) pred = (a + b) / 2;
      if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      if (filter > 4) throw std::runtime_error("bad filter");
      px[y * width + x] = static_cast<std::uint8_t>(v + pred);
    }
  }
  return px;
}

}  // namespace

TEST(IllustrationPng, RoundTripsThroughZlib) {
  const int w = 37, h = 23;
  std::vector<std::uint8_t> px(w * h);
  test::Rng rng(3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)  // gradients (Sub/Up/Paeth win) and noise (None wins)
      px[y * w + x] = static_cast<std::uint8_t>(y < 12 ? 3 * x + 5 * y : rng.next() & 255);
  const std::string png = illustration_detail::encode_png_grey(px, w, h);
  int dw = 0, dh = 0;
  EXPECT_EQ(decode_png_grey(png, dw, dh), px);
  EXPECT_EQ(dw, w);
  EXPECT_EQ(dh, h);
  EXPECT_THROW(illustration_detail::encode_png_grey(px, w + 1, h), Error);
  EXPECT_EQ(illustration_detail::base64("Man"), "TWFu");
  EXPECT_EQ(illustration_detail::base64("Ma"), "TWE=");
  EXPECT_EQ(illustration_detail::base64("M"), "TQ==");
  EXPECT_EQ(illustration_detail::base64(""), "");
}

TEST(IllustrationPng, AnalysisShadingIsLightInsideAndWhiteOutside) {
  const Cloud sphere = sample::sample_sphere(10, {30000, 14, 0, true});
  IllustrationOptions o = unaligned();
  o.style = IllustrationStyle::analysis;
  o.views = {"front"};
  for (const bool normals : {true, false}) {
    Cloud c = sphere;
    if (!normals) c.normals.clear();
    const Node root = parse(illustration_svg(c, {}, o));
    std::string href;
    visit(root, [&](const Node& n, const Node*) {
      if (n.name == "image") href = n.attr("xlink:href");
    });
    ASSERT_FALSE(href.empty());
    // base64 back to bytes
    const std::string b64 = href.substr(href.find(',') + 1);
    std::string bytes;
    int bits = 0;
    unsigned acc = 0;
    for (char ch : b64) {
      const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
      const char* at = std::strchr(table, ch);
      if (ch == '=' || !at) break;
      acc = ((acc << 6) | static_cast<unsigned>(at - table)) & 0xffffffu;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bytes += static_cast<char>((acc >> bits) & 255);
      }
    }
    int w = 0, h = 0;
    const auto px = decode_png_grey(bytes, w, h);
    // Corner: white. Centre: light grey. Upper left of the sphere (lit) lighter than lower right.
    EXPECT_EQ(px[0], 255);
    const int centre = px[(h / 2) * w + w / 2];
    EXPECT_GE(centre, 160) << "normals " << normals;
    EXPECT_LT(centre, 255) << "normals " << normals;
    const int lit = px[(h / 2 - h / 5) * w + (w / 2 - w / 5)], shaded = px[(h / 2 + h / 5) * w + (w / 2 + w / 5)];
    EXPECT_GT(lit, shaded + 20) << "normals " << normals;
  }
}

// ---- alignment ----

TEST(IllustrationAlign, RigidMotionsLeaveTheDrawingUnchanged) {
  const sample::StoneTool tool = sample::make_stone_tool(2);
  sample::SampleOptions so;
  so.points = 30000;
  so.seed = 2;
  const Cloud cloud = sample::sample_stone_tool(tool, so);
  const Illustration base = draw_illustration(cloud, {}, {});
  const Outline front = outline_of(parse(base.svg), "front");
  EXPECT_GT(base.report.up.x(), 0.99);  // tip (+x) up
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::Rng rng(seed);
    const Eigen::Matrix3d rot =
        Eigen::AngleAxisd(rng.uniform(0, 2 * M_PI), Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized())
            .toRotationMatrix();
    Cloud moved = cloud;
    for (Vec3f& p : moved.points) p = (rot * p.cast<double>() + Vec3d(100, -40, 7)).cast<float>();
    const Illustration m = draw_illustration(moved, {}, {});
    const Outline out = outline_of(parse(m.svg), "front");
    EXPECT_NEAR(out.net_area, front.net_area, 0.005 * front.net_area) << "seed " << seed;
    EXPECT_NEAR(out.hi.x() - out.lo.x(), front.hi.x() - front.lo.x(), 0.2) << "seed " << seed;
    EXPECT_NEAR(out.hi.y() - out.lo.y(), front.hi.y() - front.lo.y(), 0.2) << "seed " << seed;
    EXPECT_GT(m.report.up.dot(rot * base.report.up), 0.999) << "seed " << seed;
    EXPECT_GT(m.report.toward.dot(rot * base.report.toward), 0.999) << "seed " << seed;
    EXPECT_NEAR(m.report.right.cross(m.report.up).dot(m.report.toward), 1, 1e-9);  // a rotation, not a mirror
  }
  // Without alignment: the cloud's axes.
  const Illustration plain = draw_illustration(cloud, {}, unaligned());
  EXPECT_EQ(plain.report.up, Vec3d::UnitY());
  EXPECT_EQ(plain.report.toward, Vec3d::UnitZ());
  const Outline flat = outline_of(parse(plain.svg), "front");
  EXPECT_GT(flat.hi.x() - flat.lo.x(), flat.hi.y() - flat.lo.y());  // the tool lies along x
}

TEST(IllustrationAlign, BackIsTheFrontTurnedOverAboutTheVerticalAxis) {
  // A right triangle with its right angle at the lower left: from behind it sits lower right.
  const Cloud tri = planar(30000, 20, [](double x, double y) { return x >= -20 && y >= -20 && x + y <= 0; });
  const Node root = parse(illustration_svg(tri, {}, unaligned()));
  auto centroid_offset = [&](const char* view) {  // centroid x relative to the box centre
    const Outline o = outline_of(root, view);
    double sx = 0, a = 0;
    const auto& l = o.loops.at(0).points;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const Vec2d& p = l[i];
      const Vec2d& q = l[(i + 1) % l.size()];
      const double cross = p.x() * q.y() - q.x() * p.y();
      sx += (p.x() + q.x()) * cross;
      a += cross;
    }
    return sx / (3 * a) - (o.lo.x() + o.hi.x()) / 2;
  };
  const double front = centroid_offset("front"), back = centroid_offset("back");
  EXPECT_LT(front, -5);  // 20/3 left of the centre
  EXPECT_NEAR(back, -front, 0.2);
}

// ---- degenerate inputs ----

TEST(IllustrationEdgeCases, EmptyLinesGiveOutlineAndScaleBar) {
  const Cloud sphere = sample::sample_sphere(10, {20000, 15});
  const Illustration ill = draw_illustration(sphere, {}, {});
  const Node root = parse(ill.svg);
  EXPECT_NE(find_id(root, "front-outline"), nullptr);
  EXPECT_NE(find_id(root, "back-outline"), nullptr);
  EXPECT_NE(find_id(root, "scale-bar"), nullptr);
  std::size_t paths = 0;
  visit(root, [&](const Node& n, const Node*) { paths += n.name == "path"; });
  EXPECT_EQ(paths, 2u);
  EXPECT_EQ(ill.report.views[0].lines_drawn, 0u);
}

TEST(IllustrationEdgeCases, EmptyCloudOnePointAndNaN) {
  EXPECT_THROW(draw_illustration(Cloud{}, {}, {}), Error);
  Cloud one;
  one.points.emplace_back(1.f, 2.f, 3.f);
  Illustration single;
  ASSERT_NO_THROW(single = draw_illustration(one, {line_of({Vec3d(1, 2, 3), Vec3d(1, 2.1, 3)})}, {}));
  EXPECT_NO_THROW(parse(single.svg));
  EXPECT_GT(single.report.scale_bar, 0);
  Cloud bad = one;
  bad.points.emplace_back(std::nanf(""), 0.f, 0.f);
  EXPECT_THROW(draw_illustration(bad, {}, {}), Error);

  // NaN points in a line are skipped: the line is cut there, nothing crashes.
  const Cloud sphere = sample::sample_sphere(10, {20000, 16});
  std::vector<Vec3d> pts = circle(7.07, 7.07);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  pts[50] = Vec3d(nan, 0, 0);
  pts[120] = Vec3d(0, nan, 1);
  IllustrationOptions o = unaligned();
  o.views = {"front"};
  const Illustration cut = draw_illustration(sphere, {line_of(pts), line_of({Vec3d(nan, nan, nan)})}, o);
  EXPECT_EQ(cut.report.skipped_points, 3u);
  const Node root = parse(cut.svg);
  EXPECT_EQ(parse_path(find_id(root, "front-line0")->attr("d")).size(), 3u);
  EXPECT_EQ(find_id(root, "front-line1"), nullptr);
}

TEST(IllustrationEdgeCases, DegenerateShapesDrawWithoutError) {
  test::Rng rng(9);
  Cloud line, duplicates, far_apart;
  for (int i = 0; i < 2000; ++i) {
    line.points.emplace_back(static_cast<float>(rng.uniform(0, 50)), 0.f, 0.f);  // collinear
    duplicates.points.emplace_back(3.f, 4.f, 5.f);
    // two small discs a million units apart: the raster's cell grows to keep the grid bounded
    const float cx = i % 2 ? 1e6f : 0.f;
    const double t = rng.uniform(0, 2 * M_PI), r = std::sqrt(rng.uniform(0, 1));
    far_apart.points.emplace_back(cx + static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t)), 0.f);
  }
  for (const Cloud* c : {&line, &duplicates, &far_apart}) {
    Illustration ill;
    ASSERT_NO_THROW(ill = draw_illustration(*c, {line_of({Vec3d(0, 0, 0), Vec3d(1, 0, 0)})}, {}));
    EXPECT_NO_THROW(parse(ill.svg));
    EXPECT_GT(ill.report.scale_bar, 0);
    EXPECT_LT(ill.report.seconds, 1.0);  // the grid is bounded by the points, not the extent
  }
  // A collinear cloud has no area: no outline loop (a raster line one cell wide blurs below one
  // half), but the view still has its extent along the line.
  const Illustration thin = draw_illustration(line, {}, unaligned());
  EXPECT_EQ(outline_of(parse(thin.svg), "front").loops.size(), 0u);
  EXPECT_NEAR(thin.report.views[0].width, 50, 0.1);
}

TEST(IllustrationEdgeCases, LinesByCloudIndicesAndBadIndices) {
  const Cloud sphere = sample::sample_sphere(10, {20000, 17});
  FeatureLine byIndex;
  for (std::uint32_t i = 0; i < sphere.size(); ++i)
    if (sphere.points[i].z() > 9.5f && byIndex.points.size() < 2) byIndex.points.push_back(i);
  ASSERT_EQ(byIndex.points.size(), 2u);
  IllustrationOptions o = unaligned();
  o.views = {"front"};
  EXPECT_NE(find_id(parse(illustration_svg(sphere, {byIndex}, o)), "front-line0"), nullptr);
  byIndex.points.push_back(static_cast<std::uint32_t>(sphere.size()));
  try {
    draw_illustration(sphere, {byIndex}, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "line 0 has point index 20000");
  }
}

TEST(IllustrationEdgeCases, BadOptionsNameTheOption) {
  const Cloud sphere = sample::sample_sphere(10, {5000, 18});
  auto error_of = [&](const std::function<void(IllustrationOptions&)>& change) {
    IllustrationOptions o;
    change(o);
    try {
      draw_illustration(sphere, {}, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_CONTAINS(error_of([](auto& o) { o.scale = 0; }), "scale=0");
  EXPECT_CONTAINS(error_of([](auto& o) { o.thick_mm = -1; }), "thick_mm=-1");
  EXPECT_CONTAINS(error_of([](auto& o) { o.views = {}; }), "views is empty");
  EXPECT_CONTAINS(error_of([](auto& o) { o.views = {"front", "top"}; }), "unknown view 'top'");
  EXPECT_CONTAINS(error_of([](auto& o) { o.views = {"front", "front"}; }), "listed twice");
  EXPECT_CONTAINS(error_of([](auto& o) { o.min_loop_fraction = 1; }), "min_loop_fraction=1");
  EXPECT_CONTAINS(error_of([](auto& o) { o.spacing = std::nan(""); }), "spacing=nan");
  EXPECT_EQ(parse_illustration_style("analysis"), IllustrationStyle::analysis);
  EXPECT_STREQ(to_string(IllustrationStyle::lithic), "lithic");
  EXPECT_THROW(parse_illustration_style("pretty"), Error);
}

TEST(IllustrationEdgeCases, LargeCloudsAreRasterisedFromASubset) {
  const double r = 20;
  const Cloud disc = planar(300000, r, [&](double x, double y) { return x * x + y * y <= r * r; });
  IllustrationOptions o = unaligned();
  o.max_raster_points = 60000;
  o.views = {"front"};
  const Illustration ill = draw_illustration(disc, {}, o);
  EXPECT_NEAR(static_cast<double>(ill.report.raster_points), 60000, 1500);
  const Outline out = outline_of(parse(ill.svg), "front");
  EXPECT_NEAR(out.net_area, M_PI * r * r, 0.015 * M_PI * r * r);
  // A given spacing (of the whole cloud) is scaled to the subset's density: same drawing scale.
  o.spacing = ill.report.spacing * std::sqrt(60000.0 / 300000.0);
  const Illustration given = draw_illustration(disc, {}, o);
  EXPECT_NEAR(given.report.spacing, ill.report.spacing, 0.05 * ill.report.spacing);
}

// ---- the SVG helpers shared with the curve preview ----

TEST(SvgSupport, EscapesAndFixedPrecision) {
  EXPECT_EQ(export_detail::xml_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
  EXPECT_EQ(export_detail::fixed(1.005, 2), "1");  // 1.00 (binary 1.00499...) trimmed
  EXPECT_EQ(export_detail::fixed(12.3456), "12.35");
  EXPECT_EQ(export_detail::fixed(-0.001), "0");
  EXPECT_EQ(export_detail::fixed(-2.5, 3), "-2.5");
  EXPECT_EQ(export_detail::fixed(std::nan("")), "0");
  // The curve preview escapes curve ids in its <title>s (it did not before).
  test::TempDir dir;
  ExportedCurve curve;
  curve.id = "edge <1> & more";
  curve.points = {Vec3d(0, 0, 0), Vec3d(1, 2, 0)};
  write_curves(dir.path("c.svg"), {curve});
  Node root;
  ASSERT_NO_THROW(root = parse(test::read_text(dir.path("c.svg"))));
  std::string title;
  visit(root, [&](const Node& n, const Node*) {
    if (n.name == "title") title = n.text;
  });
  EXPECT_EQ(title, curve.id);
}

TEST(IllustrationScale, FullSizeForToolsInMillimetresElseAPrintableOneTwoFive) {
  EXPECT_EQ(automatic_scale(116, "mm"), 1);
  EXPECT_EQ(automatic_scale(20, "mm"), 1);
  EXPECT_EQ(automatic_scale(400, "mm"), 1);
  EXPECT_EQ(automatic_scale(1.0, "unit"), 200);    // a unit-size CAD model prints 200 mm long
  EXPECT_EQ(automatic_scale(0.116, "m"), 2000);    // a tool scanned in metres: 232 mm
  EXPECT_EQ(automatic_scale(5, "mm"), 50);         // a microlith, 250 mm
  EXPECT_EQ(automatic_scale(2000, "mm"), 0.1);     // a statue, 200 mm
  for (double length : {0.003, 0.7, 13.0, 999.0, 123456.0}) {
    const double printed = length * automatic_scale(length, "m");
    EXPECT_GE(printed, 100 - 1e-9) << length;
    EXPECT_LE(printed, 250 + 1e-9) << length;
  }
  EXPECT_THROW(automatic_scale(0, "mm"), Error);
}

// ---- the curve preview's background: the cloud's outline, not its points ----

TEST(CurvePreview, TheCloudIsAnOutlineBehindTheCurvesAndTheFileStaysSmall) {
  const sample::ShoeLast& last = sample::shoe_last();
  sample::SampleOptions so;
  so.points = 200000;
  const Cloud cloud = sample::sample_shoe_last(last, so);
  std::vector<ExportedCurve> curves;
  for (const sample::StyleLine& l : sample::shoe_last_style_lines(last)) {
    ExportedCurve c;
    c.id = l.name;
    c.points = l.points;
    curves.push_back(c);
  }
  CurveExportOptions options;
  options.background = &cloud;
  std::ostringstream out;
  write_curves(out, "c.svg", curves, options);
  const std::string svg = out.str();
  EXPECT_LT(svg.size(), 150000u);  // the dots were 1.2 MB
  Node root;
  ASSERT_NO_THROW(root = parse(svg));
  EXPECT_EQ(root.name, "svg");
  std::size_t polylines = 0;
  visit(root, [&](const Node& n, const Node*) { polylines += n.name == "polyline"; });
  EXPECT_EQ(polylines, curves.size());
  // The outline spans the cloud's side view (x across, z up: y is the thinnest axis): its box is
  // the cloud's, to a pixel or two; it is one closed loop.
  const Node* path = find_id(root, "cloud-outline");
  ASSERT_NE(path, nullptr);
  const std::vector<SubPath> loops = parse_path(path->attr("d"));
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].closed);
  Vec2d lo = Vec2d::Constant(1e300), hi = Vec2d::Constant(-1e300);
  for (const Vec2d& p : loops[0].points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Box3d box = bounding_box(cloud);
  const double scale = (std::stod(root.attr("width")) - 40) / box.extent().x();
  EXPECT_NEAR(hi.x() - lo.x(), box.extent().x() * scale, 5);  // the raster's cell: half a mm
  EXPECT_NEAR(hi.y() - lo.y(), box.extent().z() * scale, 5);
  EXPECT_NEAR(lo.x(), 20, 2);
  // Every point of every curve is inside the outline (even-odd rule on the loop), as they lie on
  // the surface.
  auto inside = [&](const Vec2d& q) {
    bool in = false;
    const auto& P = loops[0].points;
    for (std::size_t i = 0, j = P.size() - 1; i < P.size(); j = i++)
      if ((P[i].y() > q.y()) != (P[j].y() > q.y()) &&
          q.x() < (P[j].x() - P[i].x()) * (q.y() - P[i].y()) / (P[j].y() - P[i].y()) + P[i].x())
        in = !in;
    return in;
  };
  const double height = std::stod(root.attr("height"));
  for (const ExportedCurve& c : curves)
    for (const Vec3d& p : c.points) {
      const Vec2d q((p.x() - box.min.x()) * scale + 20, height - 20 - (p.z() - box.min.z()) * scale);
      // Points on the rim may sit on the outline: test a pixel towards the middle.
      const Vec2d towards = q + (Vec2d(500, height / 2) - q).normalized() * 1.5;
      EXPECT_TRUE(inside(towards)) << c.id << " " << p.transpose();
    }
}
