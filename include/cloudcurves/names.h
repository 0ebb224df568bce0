#pragma once
// Every name of the library's choices that the command line, the HTTP API and the files use, in
// one table per kind: modes ("smooth-spline"), statuses ("cloud-point"), methods, styles... The
// names are a contract (scripts, saved designs and the web page read them): the table is the one
// place they are spelt, and to_string / parse_name of every kind go through it. The front ends
// build their option checks, menus and /api/info from it.
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/estimate/cubic_fit.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/orientation.h>
#include <cloudcurves/estimate/smoothing.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/project/projection.h>

#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves {

template <class E>
struct Name {
  E value;
  const char* name;         // as typed and as written: "smooth-spline"
  const char* description;  // a few words for help texts and menus: "smooth spline (Def. 6)"
};

// The table of kind E, in the order help texts and menus show it; specialised in names.cpp for
// DrawMode, ProjectionMethod, ProjectionStatus, CurveStatus, FeatureType, JunctionRule,
// IllustrationStyle, PointStatus, NormalMethod, OrientationMethod and SmoothingMethod.
template <class E>
const std::vector<Name<E>>& names();

// What a kind is called in messages ("mode", "method", ...).
template <class E>
const char* kind_name();

// The name of `value`; "unknown" for a value outside the table (a cast integer).
template <class E>
const char* name_of(E value) {
  for (const Name<E>& n : names<E>())
    if (n.value == value) return n.name;
  return "unknown";
}

// "explicit, subdivide, smooth, spline or smooth-spline".
template <class E>
std::string name_list() {
  const auto& table = names<E>();
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0) out += i + 1 == table.size() ? " or " : ", ";
    out += table[i].name;
  }
  return out;
}

// The names alone, in table order (CLI11's IsMember, /api/info).
template <class E>
std::vector<std::string> all_names() {
  std::vector<std::string> out;
  for (const Name<E>& n : names<E>()) out.push_back(n.name);
  return out;
}

// The value named `text`; throws Error "unknown mode \"x\" (expected explicit, ... or
// smooth-spline)".
template <class E>
E parse_name(std::string_view text);

#define CLOUDCURVES_NAMED(E)                       \
  template <>                                      \
  const std::vector<Name<E>>& names<E>();          \
  template <>                                      \
  const char* kind_name<E>();                      \
  template <>                                      \
  E parse_name<E>(std::string_view text);
CLOUDCURVES_NAMED(DrawMode)
CLOUDCURVES_NAMED(ProjectionMethod)
CLOUDCURVES_NAMED(ProjectionStatus)
CLOUDCURVES_NAMED(CurveStatus)
CLOUDCURVES_NAMED(FeatureType)
CLOUDCURVES_NAMED(JunctionRule)
CLOUDCURVES_NAMED(IllustrationStyle)
CLOUDCURVES_NAMED(PointStatus)
CLOUDCURVES_NAMED(NormalMethod)
CLOUDCURVES_NAMED(OrientationMethod)
CLOUDCURVES_NAMED(SmoothingMethod)
#undef CLOUDCURVES_NAMED

}  // namespace cloudcurves
