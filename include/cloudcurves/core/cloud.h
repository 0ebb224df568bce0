#pragma once
// The point cloud: a plain struct of arrays. Points are float32 in a local frame whose world
// position is `origin` (a global shift, so georeferenced scans keep sub-millimetre precision);
// world = origin + point. Optional arrays are either empty or exactly one entry per point. The
// few points that float32 cannot hold as precisely as their file did (far from the origin) also
// keep their coordinates as read in `exact`; docs/reliability.md says how the origin is chosen.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves {

using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
};

// A named per-point scalar (intensity, confidence, k1, ...). Stored as float32 whatever the file
// had: integer fields up to 2^24 and float fields round-trip exactly, double fields lose digits
// beyond float precision.
struct ScalarField {
  std::string name;
  std::vector<float> values;
};

// One point's world coordinates as its file had them (see Cloud::exact).
struct ExactPoint {
  std::uint32_t source = 0;  // the point's position in the source order (what input_order holds)
  Vec3d world = Vec3d::Zero();
};

struct Cloud {
  std::vector<Vec3f> points;
  std::vector<Vec3f> normals;        // empty, or one unit vector per point
  std::vector<Rgb8> colours;         // empty, or one per point
  std::vector<ScalarField> fields;   // each with one value per point
  Vec3d origin = Vec3d::Zero();      // world coordinates of the local frame's origin
  // Empty when points are in the order they were read; otherwise input_order[i] is the position
  // in the source of the point now stored at i (see reorder_spatially). Writers restore it.
  std::vector<std::uint32_t> input_order;
  // Points whose float32 position misses their file's coordinates by more than the file's own
  // precision, sorted by source: writers give these coordinates back, computations use `points`.
  // Empty for most clouds. Code that moves points must clear it (or the writers undo the move).
  std::vector<ExactPoint> exact;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colours() const { return !colours.empty(); }

  // The field named `name`, or nullptr.
  const ScalarField* field(std::string_view name) const;
  ScalarField* field(std::string_view name);
  // Adds (or replaces) a field; `values` must have size() entries. Throws Error otherwise.
  ScalarField& set_field(std::string name, std::vector<float> values);

  // World coordinates of the point stored at i: its exact ones where the cloud keeps them.
  Vec3d world(std::size_t i) const { return exact.empty() ? Vec3d(origin + points[i].cast<double>()) : exact_world(i); }
  // The entry of `exact` for the point stored at i, or nullptr.
  const ExactPoint* exact_point(std::size_t i) const;

  // Throws Error naming the first inconsistency (array sizes, duplicate field names, a bad
  // input_order permutation, an unsorted or out-of-range `exact`). Called by writers and by
  // algorithms that take a Cloud.
  void validate() const;

 private:
  Vec3d exact_world(std::size_t i) const;
};

struct Box3d {
  Vec3d min = Vec3d::Constant(std::numeric_limits<double>::infinity());
  Vec3d max = Vec3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(min.x() <= max.x()); }
  Vec3d extent() const { return empty() ? Vec3d::Zero() : Vec3d(max - min); }
  double diagonal() const { return extent().norm(); }
};

// Axis-aligned bounding box in world coordinates (exact ones where the cloud keeps them); empty
// box for an empty cloud.
Box3d bounding_box(const Cloud& cloud);

// Bytes held by the cloud's arrays (capacity, not size), for memory reports.
std::size_t memory_bytes(const Cloud& cloud);

}  // namespace cloudcurves
