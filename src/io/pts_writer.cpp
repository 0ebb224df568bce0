// Leica PTS writer: the point count on the first line, then one point per line in Leica's
// layouts, x y z [intensity] [r g b], which Open3D, CloudCompare and this library's reader
// take by their column count. PTS holds nothing else: normals and other fields are left out
// (write_cloud's report says so).
#include <cloudcurves/core/error.h>

#include <cctype>
#include <string>

#include "readers.h"
#include "text_reader.h"
#include "world_coordinates.h"

namespace cloudcurves::io_detail {

const ScalarField* pts_intensity(const Cloud& cloud) {
  for (const auto& f : cloud.fields) {
    std::string name = f.name;
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (name == "intensity") return &f;
  }
  return nullptr;
}

void write_pts(std::ostream& out, const Cloud& cloud, const WriteOptions& options) {
  if (options.precision < 1 || options.precision > 17)
    throw Error("write_cloud: precision=" + std::to_string(options.precision) + " is outside 1..17");
  const int world = world_precision(cloud.origin.cwiseAbs().maxCoeff(), options.precision);
  const ScalarField* intensity = pts_intensity(cloud);
  std::string buffer;
  append_uint(buffer, cloud.size());
  buffer += '\n';
  WorldCoordinates coordinates(cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    append_world(buffer, coordinates, i, world, ' ');
    if (intensity) {
      buffer += ' ';
      append_double(buffer, intensity->values[i], options.precision);
    }
    if (cloud.has_colours()) {
      const Rgb8 c = cloud.colours[i];
      for (unsigned v : {unsigned(c.r), unsigned(c.g), unsigned(c.b)}) {
        buffer += ' ';
        append_uint(buffer, v);
      }
    }
    buffer += '\n';
    flush_if_full(out, buffer);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace cloudcurves::io_detail
