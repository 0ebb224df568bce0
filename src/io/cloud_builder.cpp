#include "cloud_builder.h"

#include <cloudcurves/core/error.h>

#include <algorithm>

namespace cloudcurves::io_detail {

namespace {
// Coordinates beyond this magnitude get a global shift, as float32 would lose millimetres.
constexpr double kShiftThreshold = 1.0e4;
constexpr double kShiftStep = 1000.0;

std::uint8_t to_byte(double v) {
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  return static_cast<std::uint8_t>(std::lround(v));
}
}  // namespace

CloudBuilder::CloudBuilder(std::vector<Column> columns, std::string source, const ReadOptions& options)
    : columns_(std::move(columns)), source_(std::move(source)), strict_(options.strict) {
  for (int c = 0; c < static_cast<int>(columns_.size()); ++c) {
    auto set_once = [&](int& slot, const char* what) {
      if (slot >= 0) throw Error(source_ + ": property '" + what + "' appears twice");
      slot = c;
    };
    switch (columns_[c].role) {
      case Role::x: set_once(ix_, "x"); break;
      case Role::y: set_once(iy_, "y"); break;
      case Role::z: set_once(iz_, "z"); break;
      case Role::nx: set_once(inormal_[0], "nx"); break;
      case Role::ny: set_once(inormal_[1], "ny"); break;
      case Role::nz: set_once(inormal_[2], "nz"); break;
      case Role::red: set_once(icolour_[0], "red"); break;
      case Role::green: set_once(icolour_[1], "green"); break;
      case Role::blue: set_once(icolour_[2], "blue"); break;
      case Role::field: field_columns_.push_back(c); break;
      case Role::ignore: break;
    }
  }
  if (ix_ < 0 || iy_ < 0 || iz_ < 0) throw Error(source_ + ": no x, y and z coordinates declared");
  // Partial normal or colour triples are kept as plain fields.
  auto demote = [&](int (&slots)[3]) {
    if (std::count(slots, slots + 3, -1) == 0) return;
    for (int& s : slots) {
      if (s < 0) continue;
      columns_[s].role = Role::field;
      field_columns_.push_back(s);
      s = -1;
    }
  };
  demote(inormal_);
  demote(icolour_);
  std::sort(field_columns_.begin(), field_columns_.end());
  for (int c : field_columns_) {
    std::string name = columns_[c].name.empty() ? "field" + std::to_string(c) : columns_[c].name;
    for (const auto& f : cloud_.fields)
      if (f.name == name) throw Error(source_ + ": property '" + name + "' appears twice");
    cloud_.fields.push_back({name, {}});
  }
}

void CloudBuilder::reserve(std::size_t points) {
  // Guard against header counts that lie: never reserve more than a sane amount up front.
  points = std::min<std::size_t>(points, 1u << 24);
  cloud_.points.reserve(points);
  if (inormal_[0] >= 0) cloud_.normals.reserve(points);
  if (icolour_[0] >= 0) cloud_.colours.reserve(points);
  for (auto& f : cloud_.fields) f.values.reserve(points);
}

void CloudBuilder::add(const double* v, const char* where_kind, std::size_t where) {
  const double x = v[ix_], y = v[iy_], z = v[iz_];
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    if (strict_)
      throw Error(source_ + ": " + where_kind + " " + std::to_string(where) +
                  ": non-finite coordinate (--strict refuses NaN/Inf points)");
    ++dropped_;
    return;
  }
  if (!origin_set_) {
    origin_set_ = true;
    const Vec3d p(x, y, z);
    if (p.cwiseAbs().maxCoeff() > kShiftThreshold)
      cloud_.origin = (p / kShiftStep).array().round().matrix() * kShiftStep;
  }
  if (cloud_.points.size() >= std::numeric_limits<std::uint32_t>::max())
    throw Error(source_ + ": more than 4294967295 points are not supported");
  cloud_.points.emplace_back(static_cast<float>(x - cloud_.origin.x()),
                             static_cast<float>(y - cloud_.origin.y()),
                             static_cast<float>(z - cloud_.origin.z()));
  if (inormal_[0] >= 0) {
    Vec3f n(static_cast<float>(v[inormal_[0]]), static_cast<float>(v[inormal_[1]]),
            static_cast<float>(v[inormal_[2]]));
    if (!n.allFinite()) n.setZero();
    cloud_.normals.push_back(n);
  }
  if (icolour_[0] >= 0) {
    cloud_.colours.push_back({to_byte(v[icolour_[0]] * columns_[icolour_[0]].colour_scale),
                              to_byte(v[icolour_[1]] * columns_[icolour_[1]].colour_scale),
                              to_byte(v[icolour_[2]] * columns_[icolour_[2]].colour_scale)});
  }
  for (std::size_t f = 0; f < field_columns_.size(); ++f)
    cloud_.fields[f].values.push_back(static_cast<float>(v[field_columns_[f]]));
}

Cloud CloudBuilder::finish(ReadReport& report) {
  report.dropped_nonfinite = dropped_;
  if (dropped_ > 0)
    report.warnings.push_back(source_ + ": dropped " + std::to_string(dropped_) +
                              " point(s) with NaN/Inf coordinates");
  if (!cloud_.normals.empty()) {
    bool any = false;
    for (auto& n : cloud_.normals) {
      const float len = n.norm();
      if (len > 0) {
        n /= len;
        any = true;
      }
    }
    if (!any) {
      cloud_.normals.clear();
      cloud_.normals.shrink_to_fit();
    }
  }
  return std::move(cloud_);
}

}  // namespace cloudcurves::io_detail
