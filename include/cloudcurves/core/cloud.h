#pragma once
// The point cloud: a plain struct of arrays. Points are float32 in a local frame whose world
// position is `origin` (a global shift, so georeferenced scans keep sub-millimetre precision);
// world = origin + point. Optional arrays are either empty or exactly one entry per point.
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

struct Cloud {
  std::vector<Vec3f> points;
  std::vector<Vec3f> normals;        // empty, or one unit vector per point
  std::vector<Rgb8> colours;         // empty, or one per point
  std::vector<ScalarField> fields;   // each with one value per point
  Vec3d origin = Vec3d::Zero();      // world coordinates of the local frame's origin
  // Empty when points are in the order they were read; otherwise input_order[i] is the position
  // in the source of the point now stored at i (see reorder_spatially). Writers restore it.
  std::vector<std::uint32_t> input_order;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colours() const { return !colours.empty(); }

  // The field named `name`, or nullptr.
  const ScalarField* field(std::string_view name) const;
  ScalarField* field(std::string_view name);
  // Adds (or replaces) a field; `values` must have size() entries. Throws Error otherwise.
  ScalarField& set_field(std::string name, std::vector<float> values);

  Vec3d world(std::size_t i) const { return origin + points[i].cast<double>(); }

  // Throws Error naming the first inconsistency (array sizes, duplicate field names, a bad
  // input_order permutation). Called by writers and by algorithms that take a Cloud.
  void validate() const;
};

struct Box3d {
  Vec3d min = Vec3d::Constant(std::numeric_limits<double>::infinity());
  Vec3d max = Vec3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(min.x() <= max.x()); }
  Vec3d extent() const { return empty() ? Vec3d::Zero() : Vec3d(max - min); }
  double diagonal() const { return extent().norm(); }
};

// Axis-aligned bounding box in world coordinates; empty box for an empty cloud.
Box3d bounding_box(const Cloud& cloud);

// Bytes held by the cloud's arrays (capacity, not size), for memory reports.
std::size_t memory_bytes(const Cloud& cloud);

}  // namespace cloudcurves
