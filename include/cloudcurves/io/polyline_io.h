#pragma once
// Polyline output for curves and feature lines: OBJ with `v` and `l` records (one `l` per
// polyline, its vertices in order) and PLY with vertex and edge elements. Coordinates are world
// coordinates in double. Written atomically (temporary file + rename).
#include <Eigen/Core>
#include <ostream>
#include <string>
#include <vector>

namespace cloudcurves {

struct Polyline {
  std::vector<Eigen::Vector3d> points;
  bool closed = false;  // a loop: OBJ's `l` ends on its first index again, PLY has the closing
                        // edge (points do not repeat the first point); read back as open with
                        // the first point repeated last
};

// Extension .obj or .ply; throws Error for others, for a polyline with fewer than 2 points,
// or for a non-finite coordinate.
void write_polylines(const std::string& path, const std::vector<Polyline>& polylines);
// The same bytes into `out`; `name`'s extension (.obj or .ply) picks the format, and messages
// name it. Nothing is written when a check fails.
void write_polylines(std::ostream& out, const std::string& name, const std::vector<Polyline>& polylines);
// Reads back what write_polylines writes (and OBJ `l` records in general), for tests and tools.
std::vector<Polyline> read_polylines(const std::string& path);

}  // namespace cloudcurves
