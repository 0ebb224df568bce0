#pragma once
// Triangle meshes read from OFF and OBJ files, for sampling point clouds from CAD-like models
// (CGAL's fandisk, scanned meshes). Polygons are split into triangle fans.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/io/cloud_io.h>

#include <array>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace cloudcurves {

struct TriangleMesh {
  std::vector<Vec3d> vertices;                         // world coordinates, file order
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into vertices
};

// Reads the vertices and faces of an OFF or OBJ file (by extension). Faces with fewer than three
// vertices, indices out of range, non-finite vertices and files without faces throw Error naming
// the file and line; faces with a repeated vertex are kept (they have zero area and are never
// sampled).
TriangleMesh read_triangle_mesh(const std::string& path);
// The same from a stream of an OFF or OBJ file; `name` is used in messages only (for fuzzing and
// in-memory data). Throws Error for any other format.
TriangleMesh read_triangle_mesh(std::istream& in, CloudFormat format, const std::string& name);

}  // namespace cloudcurves
