// Wavefront OBJ vertices: 'v' (with MeshLab's optional vertex colours) and 'vn' records; faces are
// counted, every other record is ignored. Rules in docs/formats.md, section "OBJ".
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cloud_builder.h"
#include "readers.h"
#include "text_reader.h"
#include "world_coordinates.h"

namespace cloudcurves::io_detail {

namespace {

constexpr std::size_t kMaxValues = 16;

class ObjReader {
 public:
  ObjReader(std::istream& in, const std::string& name, const ReadOptions& options)
      : name_(name), options_(options), reader_(in, name) {}
  ReadResult read();

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(reader_.line_number()) + ": " + what);
  }
  // The values of a 'v' or 'vn' record, or an Error naming the token that is not a number.
  std::size_t parse_values(std::string_view rest, const char* keyword, double* values);

  const std::string& name_;
  const ReadOptions& options_;
  TextReader reader_;
};

std::size_t ObjReader::parse_values(std::string_view rest, const char* keyword, double* values) {
  const std::size_t n = parse_numbers(rest, '\0', values, kMaxValues);
  if (n != kNotNumbers && n <= kMaxValues) return n;
  std::string_view tokens[kMaxValues];
  const std::size_t count = split_tokens(rest, '\0', tokens, kMaxValues);
  double ignored;
  for (std::size_t i = 0; i < count; ++i)
    if (!parse_double(tokens[i], ignored))
      fail(quoted_text(tokens[i], 64) + " in a '" + keyword + "' record is not a number");
  fail(std::string("more than ") + std::to_string(kMaxValues) + " values in a '" + keyword + "' record");
}

ReadResult ObjReader::read() {
  ReadResult result;
  result.report.format = CloudFormat::obj;
  result.report.encoding = "ascii";
  // Buffered because 'vn' records may follow all 'v' records and only count equality tells
  // whether they are per-vertex normals.
  std::vector<double> positions;
  std::vector<float> colours, normals;
  std::size_t coloured = 0;
  float max_colour = 0;
  double values[kMaxValues + 1];
  std::string_view line;
  while (reader_.next(line)) {
    std::size_t b = 0;
    while (b < line.size() && (line[b] == ' ' || line[b] == '\t')) ++b;
    std::size_t e = b;
    while (e < line.size() && line[e] != ' ' && line[e] != '\t' && line[e] != '\r') ++e;
    const std::string_view keyword = line.substr(b, e - b);
    const std::string_view rest = line.substr(e);
    if (keyword == "v") {
      const std::size_t n = parse_values(rest, "v", values);
      // x y z [w] or x y z r g b [a]: w (a rational weight) and a are ignored.
      if (n != 3 && n != 4 && n != 6 && n != 7)
        fail("a 'v' record has " + std::to_string(n) + " values (3, 4, 6 or 7 expected)");
      if (options_.strict && !(std::isfinite(values[0]) && std::isfinite(values[1]) && std::isfinite(values[2])))
        fail("non-finite coordinate (--strict refuses NaN/Inf points)");
      positions.insert(positions.end(), values, values + 3);
      if (n >= 6) {
        ++coloured;
        for (int k = 3; k < 6; ++k) {
          colours.push_back(static_cast<float>(values[k]));
          if (values[k] > max_colour) max_colour = static_cast<float>(values[k]);
        }
      }
    } else if (keyword == "vn") {
      const std::size_t n = parse_values(rest, "vn", values);
      if (n != 3) fail("a 'vn' record has " + std::to_string(n) + " values (3 expected)");
      normals.insert(normals.end(), values, values + 3);
    } else if (keyword == "f") {
      ++result.report.faces;
    }
  }

  const std::size_t nv = positions.size() / 3;
  const bool use_normals = nv > 0 && normals.size() == positions.size();
  if (!use_normals && !normals.empty())
    result.report.warnings.push_back(name_ + ": " + std::to_string(normals.size() / 3) + " 'vn' records for " +
                                     std::to_string(nv) + " vertices; normals ignored");
  const bool use_colours = nv > 0 && coloured == nv;
  if (!use_colours && coloured > 0)
    result.report.warnings.push_back(name_ + ": only " + std::to_string(coloured) + " of " + std::to_string(nv) +
                                     " 'v' records have colours; colours ignored");
  std::vector<Column> columns = {{Role::x, "x"}, {Role::y, "y"}, {Role::z, "z"}};
  if (use_normals) columns.insert(columns.end(), {{Role::nx, "nx"}, {Role::ny, "ny"}, {Role::nz, "nz"}});
  // Colours are floats in 0..1 (MeshLab); a file with any component above 1 uses 0..255.
  const double scale = max_colour <= 1 ? 255 : 1;
  if (use_colours)
    columns.insert(columns.end(), {{Role::red, "red", scale}, {Role::green, "green", scale}, {Role::blue, "blue", scale}});
  CloudBuilder builder(std::move(columns), name_, options_, Written::text);
  builder.reserve(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    double record[9];
    std::size_t k = 0;
    for (int c = 0; c < 3; ++c) record[k++] = positions[3 * i + c];
    if (use_normals)
      for (int c = 0; c < 3; ++c) record[k++] = normals[3 * i + c];
    if (use_colours)
      for (int c = 0; c < 3; ++c) record[k++] = colours[3 * i + c];
    builder.add(record, "vertex", i + 1);
  }
  result.cloud = builder.finish(result.report);
  return result;
}

}  // namespace

ReadResult read_obj(std::istream& in, const std::string& name, const ReadOptions& options) {
  return ObjReader(in, name, options).read();
}

void write_obj(std::ostream& out, const Cloud& cloud, const WriteOptions& options) {
  const int world = world_precision(cloud.origin.cwiseAbs().maxCoeff(), options.precision);
  const int precision = std::clamp(options.precision, 1, 17);
  std::string buffer = "# cloudcurves: ";
  append_uint(buffer, cloud.size());
  buffer += cloud.has_normals() ? " vertices with normals\n" : " vertices\n";
  auto row = [&](const char* keyword, double x, double y, double z, int digits) {
    buffer += keyword;
    append_double(buffer, x, digits);
    buffer += ' ';
    append_double(buffer, y, digits);
    buffer += ' ';
    append_double(buffer, z, digits);
    buffer += '\n';
    flush_if_full(out, buffer);
  };
  WorldCoordinates coordinates(cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    buffer += "v ";
    append_world(buffer, coordinates, i, world, ' ');
    buffer += '\n';
    flush_if_full(out, buffer);
  }
  if (cloud.has_normals())
    for (const Vec3f& n : cloud.normals) row("vn ", n.x(), n.y(), n.z(), precision);
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace cloudcurves::io_detail
