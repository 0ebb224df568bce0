#pragma once
// Internal: collects records from any reader into a Cloud, so that every format handles
// NaN/Inf points, the global shift, exact coordinates and optional arrays the same way.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/io/cloud_io.h>

#include <cmath>
#include <string>
#include <vector>

namespace cloudcurves::io_detail {

// What one column of a record means.
enum class Role { x, y, z, nx, ny, nz, red, green, blue, field, ignore };

struct Column {
  Role role = Role::ignore;
  std::string name;          // field name for Role::field
  double colour_scale = 1;   // multiplies red/green/blue (255 for float colours in [0, 1])
};

// How the file wrote its coordinates, which says how precise they are: text is as precise as its
// last digit (a float32 position within half of it holds the value as well as the file did);
// binary values are exact, so any difference counts; float32 ones (x, y and z all float32) need
// no check while the origin is zero.
enum class Written { text, binary, float32 };

class CloudBuilder {
 public:
  // `columns` must contain x, y and z exactly once. Throws Error naming `source` otherwise.
  CloudBuilder(std::vector<Column> columns, std::string source, const ReadOptions& options, Written written);

  void reserve(std::size_t points);
  // One record, values in column order. `where` names the record for --strict messages
  // (e.g. "line 12" or "byte 4096"). Non-finite positions are dropped and counted.
  void add(const double* values, const char* where_kind, std::size_t where);
  // `records` records of columns() values each, one after the other: the same as add() on each,
  // record i named `first_where + i * where_step`, with the per-point checks hoisted out (the
  // binary readers' fast path).
  void add_many(const double* values, std::size_t records, const char* where_kind, std::size_t first_where,
                std::size_t where_step);

  std::size_t columns() const { return columns_.size(); }
  std::size_t points() const { return cloud_.points.size(); }
  std::size_t dropped() const { return dropped_; }

  // Moves the cloud out; normals that are all zero are dropped, others are normalised unless they
  // are unit within 1e-5 already.
  Cloud finish(ReadReport& report);

 private:
  // The origin from the records held back so far, which then go through add() again.
  void choose_origin();
  // Stores the point of record `v`, its position already known to be finite.
  void store(const double* v, const char* where_kind, std::size_t where);
  // Whether the float32 local position `local` holds world coordinate `x` (axis a) as precisely
  // as the file wrote it.
  bool holds(double x, float local, int a) const;
  // Adds the point stored at `index` to Cloud::exact unless float32 holds it (holds()).
  void check_held(const Vec3d& world, const Vec3f& local, std::size_t index);

  std::vector<Column> columns_;
  std::string source_;
  bool strict_;
  int ix_ = -1, iy_ = -1, iz_ = -1;
  int inormal_[3] = {-1, -1, -1};
  int icolour_[3] = {-1, -1, -1};
  std::vector<int> field_columns_;
  Written written_;
  bool origin_set_ = false;
  // Until the origin is chosen: the first records (values, and where each was) held back.
  std::size_t held_limit_ = 0;
  std::vector<double> held_;
  std::vector<std::size_t> held_where_;
  const char* held_kind_ = "line";
  std::size_t dropped_ = 0;
  double worst_float_error_ = 0;  // over the points kept in Cloud::exact
  double spread_ = 0;             // of the held-back points: the cloud's size
  Cloud cloud_;
};

}  // namespace cloudcurves::io_detail
