#include "cloud_builder.h"

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <cstdio>

#include "core/huge_pages.h"

namespace cloudcurves::io_detail {

namespace {
// The origin is the per-axis median of the first points read, rounded to a multiple of
// kShiftStep, when that median lies beyond kShiftThreshold: float32 would lose millimetres there.
// A median, so that a first point far off (0 0 0 before a georeferenced scan, a stray 1e20)
// cannot put the origin away from the rest.
constexpr double kShiftThreshold = 1.0e4;
constexpr double kShiftStep = 1000.0;
constexpr std::size_t kOriginRecords = 65536;      // the median of at most this many points,
constexpr std::size_t kOriginBytes = 4u << 20;     // held back in at most this many bytes

// 10^k for k in [-kPowRange, kPowRange]; exact for |k| <= 22.
constexpr int kPowRange = 330;
const std::array<double, 2 * kPowRange + 1> kPowersOfTen = [] {
  std::array<double, 2 * kPowRange + 1> t{};
  for (int k = -kPowRange; k <= kPowRange; ++k) t[k + kPowRange] = std::pow(10.0, k);
  return t;
}();
inline double pow10(int k) { return kPowersOfTen[k + kPowRange]; }

// m rounded to the nearest integer, without a libm call (this runs for most text coordinates):
// adding 1.5 * 2^52 leaves no fraction bits. Values beyond 2^51 are integers already.
inline double round_to_integer(double m) {
  if (!(std::abs(m) < 0x1p51)) return m;
  return (m + 0x1.8p52) - 0x1.8p52;  // IEEE arithmetic: the compiler may not fold this to m
}

// For each binary exponent k, the smallest j with 10^j >= 2^k: a width in [2^k, 2^(k+1)) then
// needs 10^j or 10^(j+1).
constexpr int kMinExponent2 = -1074, kMaxExponent2 = 1023;
const std::array<std::int16_t, kMaxExponent2 - kMinExponent2 + 1> kDecimalOfBinary = [] {
  std::array<std::int16_t, kMaxExponent2 - kMinExponent2 + 1> t{};
  for (int k = kMinExponent2; k <= kMaxExponent2; ++k) {
    int j = static_cast<int>(std::ceil(k * 0.30102999566398120)) - 1;
    while (pow10(std::max(j, -kPowRange)) < std::ldexp(1.0, k)) ++j;
    t[k - kMinExponent2] = static_cast<std::int16_t>(std::clamp(j, -kPowRange, kPowRange));
  }
  return t;
}();

// Whether `x` is a whole multiple of the smallest power of ten >= `width` (> 0, finite), up to
// the rounding of decimal text to binary: a decimal with no digit finer than that power.
inline bool decimal_multiple(double x, double width) {
  std::uint64_t bits;
  std::memcpy(&bits, &width, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  // floor(log2(width)); subnormals count as the least exponent, infinity as the greatest
  const int exponent2 = biased == 0 ? kMinExponent2 : std::min(biased - 1023, kMaxExponent2);
  int j = kDecimalOfBinary[exponent2 - kMinExponent2];
  while (j < kPowRange && pow10(j) < width) ++j;  // once at most, but for subnormal widths
  const double m = j <= 0 ? x * pow10(-j) : x / pow10(j);
  return std::abs(m - round_to_integer(m)) <= std::abs(m) * 0x1p-50;
}

std::uint8_t to_byte(double v) {
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  return static_cast<std::uint8_t>(std::lround(v));
}
}  // namespace

CloudBuilder::CloudBuilder(std::vector<Column> columns, std::string source, const ReadOptions& options,
                           Written written)
    : columns_(std::move(columns)), source_(std::move(source)), strict_(options.strict), written_(written) {
  held_limit_ = std::clamp<std::size_t>(kOriginBytes / (sizeof(double) * std::max<std::size_t>(1, columns_.size())), 1,
                                        kOriginRecords);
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
  core_detail::advise_huge_pages(cloud_.points);
  core_detail::advise_huge_pages(cloud_.normals);
  core_detail::advise_huge_pages(cloud_.colours);
  for (auto& f : cloud_.fields) core_detail::advise_huge_pages(f.values);
}

bool CloudBuilder::holds(double x, float local, int a) const {
  const double error = std::abs(x - (cloud_.origin[a] + static_cast<double>(local)));
  if (error == 0) return true;
  return written_ == Written::text && decimal_multiple(x, 2 * error);
}

void CloudBuilder::check_held(const Vec3d& world, const Vec3f& local, std::size_t index) {
  if (holds(world.x(), local.x(), 0) && holds(world.y(), local.y(), 1) && holds(world.z(), local.z(), 2)) return;
  worst_float_error_ = std::max(worst_float_error_, (world - cloud_.origin - local.cast<double>()).cwiseAbs().maxCoeff());
  cloud_.exact.push_back({static_cast<std::uint32_t>(index), world});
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
    held_.insert(held_.end(), v, v + columns_.size());
    held_where_.push_back(where);
    held_kind_ = where_kind;
    if (held_where_.size() >= held_limit_) choose_origin();
    return;
  }
  store(v, where_kind, where);
}

void CloudBuilder::choose_origin() {
  origin_set_ = true;
  const std::size_t n = held_where_.size(), stride = columns_.size();
  if (n > 0) {
    std::vector<double> values(n);
    Vec3d median;
    const int axis_column[3] = {ix_, iy_, iz_};
    for (int a = 0; a < 3; ++a) {
      for (std::size_t r = 0; r < n; ++r) values[r] = held_[r * stride + axis_column[a]];
      std::nth_element(values.begin(), values.begin() + (n - 1) / 2, values.end());
      median[a] = values[(n - 1) / 2];
      // The spread of the middle 80%: the cloud's size, for telling far points from fine digits.
      std::nth_element(values.begin(), values.begin() + n / 10, values.end());
      const double low = values[n / 10];
      std::nth_element(values.begin(), values.begin() + (n - 1 - n / 10), values.end());
      spread_ = std::max(spread_, values[n - 1 - n / 10] - low);
    }
    if (median.cwiseAbs().maxCoeff() > kShiftThreshold)
      cloud_.origin = (median / kShiftStep).array().round().matrix() * kShiftStep;
  }
  const std::vector<double> held = std::move(held_);
  const std::vector<std::size_t> where = std::move(held_where_);
  held_ = {};
  held_where_ = {};
  for (std::size_t r = 0; r < n; ++r) store(held.data() + r * stride, held_kind_, where[r]);
}

void CloudBuilder::store(const double* v, const char* where_kind, std::size_t where) {
  const double x = v[ix_], y = v[iy_], z = v[iz_];
  // A finite coordinate far from the origin (1e300 after 1.0) overflows float: no point either.
  const Vec3f local(static_cast<float>(x - cloud_.origin.x()), static_cast<float>(y - cloud_.origin.y()),
                    static_cast<float>(z - cloud_.origin.z()));
  if (!local.allFinite()) {
    if (strict_)
      throw Error(source_ + ": " + where_kind + " " + std::to_string(where) +
                  ": coordinate beyond float range from the cloud's origin (--strict refuses such points)");
    ++dropped_;
    return;
  }
  if (cloud_.points.size() >= std::numeric_limits<std::uint32_t>::max())
    throw Error(source_ + ": more than 4294967295 points are not supported");
  if (!(written_ == Written::float32 && cloud_.origin.isZero())) check_held(Vec3d(x, y, z), local, cloud_.points.size());
  cloud_.points.push_back(local);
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

void CloudBuilder::add_many(const double* v, std::size_t records, const char* where_kind, std::size_t first_where,
                            std::size_t where_step) {
  const std::size_t stride = columns_.size();
  std::size_t r = 0;
  // Until the origin is chosen, and near the point limit, one at a time.
  for (; r < records && !origin_set_; ++r) add(v + r * stride, where_kind, first_where + r * where_step);
  const std::size_t base = cloud_.points.size();
  if (base + (records - r) >= std::numeric_limits<std::uint32_t>::max()) {
    for (; r < records; ++r) add(v + r * stride, where_kind, first_where + r * where_step);
    return;
  }
  const bool normals = inormal_[0] >= 0, colours = icolour_[0] >= 0;
  auto resize_all = [&](std::size_t n) {
    cloud_.points.resize(n);
    if (normals) cloud_.normals.resize(n);
    if (colours) cloud_.colours.resize(n);
    for (auto& f : cloud_.fields) f.values.resize(n);
  };
  resize_all(base + (records - r));
  // Locals, so the stores below cannot make the compiler reload members on every point.
  const Vec3d o = cloud_.origin;
  const int ix = ix_, iy = iy_, iz = iz_;
  const int in0 = inormal_[0], in1 = inormal_[1], in2 = inormal_[2];
  const int ic0 = icolour_[0], ic1 = icolour_[1], ic2 = icolour_[2];
  const double cs0 = colours ? columns_[ic0].colour_scale : 1, cs1 = colours ? columns_[ic1].colour_scale : 1,
               cs2 = colours ? columns_[ic2].colour_scale : 1;
  Vec3f* const points = cloud_.points.data();
  Vec3f* const normal = normals ? cloud_.normals.data() : nullptr;
  Rgb8* const colour = colours ? cloud_.colours.data() : nullptr;
  const std::size_t nfields = field_columns_.size();
  const bool always_held = written_ == Written::float32 && o.isZero();  // float -> double -> float
  std::size_t k = base;
  for (; r < records; ++r) {
    const double* row = v + r * stride;
    const double x = row[ix], y = row[iy], z = row[iz];
    const Vec3f local(static_cast<float>(x - o.x()), static_cast<float>(y - o.y()), static_cast<float>(z - o.z()));
    // NaN/Inf input, or finite but beyond float range from the origin: as add() does.
    if (!local.allFinite()) {
      if (strict_) {
        resize_all(k);
        add(row, where_kind, first_where + r * where_step);  // throws the --strict message
      }
      ++dropped_;
      continue;
    }
    points[k] = local;
    // Exactly held (binary floats, whole numbers): done. Otherwise, as precisely as the file?
    if (!always_held) {
      const bool exact = (o.x() + static_cast<double>(local.x()) == x) & (o.y() + static_cast<double>(local.y()) == y) &
                         (o.z() + static_cast<double>(local.z()) == z);
      if (__builtin_expect(!exact, 0)) check_held(Vec3d(x, y, z), local, k);
    }
    if (normal) {
      Vec3f n(static_cast<float>(row[in0]), static_cast<float>(row[in1]), static_cast<float>(row[in2]));
      if (!n.allFinite()) n.setZero();
      normal[k] = n;
    }
    if (colour) colour[k] = {to_byte(row[ic0] * cs0), to_byte(row[ic1] * cs1), to_byte(row[ic2] * cs2)};
    for (std::size_t f = 0; f < nfields; ++f)
      cloud_.fields[f].values[k] = static_cast<float>(row[field_columns_[f]]);
    ++k;
  }
  resize_all(k);
}

Cloud CloudBuilder::finish(ReadReport& report) {
  if (!origin_set_) choose_origin();
  report.dropped_nonfinite = dropped_;
  if (dropped_ > 0)
    report.warnings.push_back(source_ + ": dropped " + std::to_string(dropped_) +
                              " point(s) with NaN/Inf coordinates");
  // Exact points are kept silently when float32 misses only digits finer than its own steps at
  // the cloud's size (a text file with more digits than float32 has); a warning when it misses
  // far more, which means points far from the others (float32 steps there are coarse).
  if (!cloud_.exact.empty() && worst_float_error_ > spread_ * 0x1p-20) {
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  " point(s) lie far from the others (most are within %.3g of each other): float32 holds them "
                  "to within %.3g only",
                  spread_, worst_float_error_);
    report.warnings.push_back(source_ + ": " + std::to_string(cloud_.exact.size()) + detail +
                              "; computations use those positions, written files the coordinates as read");
  }
  if (!cloud_.normals.empty()) {
    // A normal already unit to the digits files print (PCL and Open3D write 6 to 8) is kept as
    // written, so that it reads back exactly; others are normalised.
    constexpr float kUnitTolerance = 1e-5f;
    bool any = false;
    for (auto& n : cloud_.normals) {
      const float len = n.norm();
      if (len > 0) {
        if (std::abs(len - 1) > kUnitTolerance) n /= len;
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
