// Faces of OFF and OBJ files. The vertices come from the cloud readers (strict, so no vertex is
// dropped and face indices stay valid); a second pass over the text reads the faces.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/io/mesh_io.h>

#include <charconv>
#include <fstream>
#include <iterator>
#include <sstream>

#include "text_reader.h"

namespace cloudcurves {

namespace {

using io_detail::TextReader;

class FaceParser {
 public:
  FaceParser(const std::string& path, std::size_t vertex_count, TriangleMesh& mesh)
      : path_(path), vertex_count_(vertex_count), mesh_(mesh) {}

  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw Error(path_ + ": line " + std::to_string(line) + ": " + what);
  }

  // A polygon given by its vertex indices (0-based), split into a fan.
  void add_polygon(const std::vector<long long>& polygon, std::size_t line) {
    if (polygon.size() < 3) fail(line, "a face needs at least 3 vertices, found " + std::to_string(polygon.size()));
    for (long long index : polygon)
      if (index < 0 || static_cast<unsigned long long>(index) >= vertex_count_)
        fail(line, "face vertex " + std::to_string(index) + " is out of range (" + std::to_string(vertex_count_) +
                       " vertices)");
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      mesh_.triangles.push_back({static_cast<std::uint32_t>(polygon[0]), static_cast<std::uint32_t>(polygon[k]),
                                 static_cast<std::uint32_t>(polygon[k + 1])});
  }

 private:
  const std::string& path_;
  std::size_t vertex_count_;
  TriangleMesh& mesh_;
};

bool parse_integer(std::string_view token, long long& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return io_detail::trim(hash == std::string_view::npos ? line : line.substr(0, hash));
}

void read_off_faces(std::istream& in, const std::string& name, FaceParser& parser, std::size_t vertex_count) {
  TextReader reader(in, name);
  std::string_view line, content;
  auto next_content = [&] {
    while (reader.next(line)) {
      content = strip_comment(line);
      if (!content.empty()) return true;
    }
    return false;
  };
  // The header keyword, maybe with the counts on the same line, then the counts.
  next_content();
  std::string_view tokens[8];
  std::size_t n = io_detail::split_tokens(content, '\0', tokens, 8);
  long long face_count = 0;
  if (n == 1) {
    next_content();
    n = io_detail::split_tokens(content, '\0', tokens, 8);
    parse_integer(tokens[1], face_count);
  } else {
    parse_integer(tokens[2], face_count);
  }
  for (std::size_t i = 0; i < vertex_count; ++i) next_content();
  std::vector<std::string_view> parts(1024);
  std::vector<long long> polygon;
  for (long long f = 0; f < face_count; ++f) {
    if (!next_content())
      parser.fail(reader.line_number(), "the file ends after " + std::to_string(f) + " of " +
                                            std::to_string(face_count) + " faces");
    const std::size_t got = io_detail::split_tokens(content, '\0', parts.data(), parts.size());
    long long k = 0;
    if (!parse_integer(parts[0], k) || k < 0) parser.fail(reader.line_number(), "bad face vertex count");
    if (got == parts.size()) parser.fail(reader.line_number(), "a face with more than 1022 vertices is not supported");
    if (static_cast<std::size_t>(k) + 1 > got)
      parser.fail(reader.line_number(), "a face announces " + std::to_string(k) + " vertices but lists " +
                                            std::to_string(got - 1));
    polygon.clear();
    for (long long j = 0; j < k; ++j) {
      long long index = 0;
      if (!parse_integer(parts[static_cast<std::size_t>(j) + 1], index))
        parser.fail(reader.line_number(), "'" + std::string(parts[static_cast<std::size_t>(j) + 1].substr(0, 40)) +
                                              "' is not a vertex index");
      polygon.push_back(index);
    }
    parser.add_polygon(polygon, reader.line_number());
  }
}

void read_obj_faces(std::istream& in, const std::string& name, FaceParser& parser) {
  TextReader reader(in, name);
  std::string_view line;
  std::vector<std::string_view> parts(1024);
  std::vector<long long> polygon;
  long long vertices_so_far = 0;
  while (reader.next(line)) {
    const std::string_view content = strip_comment(line);
    if (content.size() < 2) continue;
    if (content[0] == 'v' && (content[1] == ' ' || content[1] == '\t')) {
      ++vertices_so_far;
      continue;
    }
    if (content[0] != 'f' || (content[1] != ' ' && content[1] != '\t')) continue;
    const std::size_t got = io_detail::split_tokens(content.substr(1), '\0', parts.data(), parts.size());
    if (got == parts.size()) parser.fail(reader.line_number(), "a face with more than 1022 vertices is not supported");
    polygon.clear();
    for (std::size_t j = 0; j < got; ++j) {
      // v, v/vt, v/vt/vn or v//vn; negative indices count back from the last vertex read.
      const std::string_view token = parts[j].substr(0, parts[j].find('/'));
      long long index = 0;
      if (!parse_integer(token, index) || index == 0)
        parser.fail(reader.line_number(), quoted_text(parts[j], 40) + " is not a vertex reference");
      polygon.push_back(index > 0 ? index - 1 : vertices_so_far + index);
    }
    parser.add_polygon(polygon, reader.line_number());
  }
}

}  // namespace

TriangleMesh read_triangle_mesh(std::istream& in, CloudFormat format, const std::string& name) {
  if (format != CloudFormat::off && format != CloudFormat::obj)
    throw Error(name + ": meshes are read from OFF or OBJ files");
  // Two passes (vertices by the cloud reader, then the faces): the bytes are kept for both.
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(name + ": read error");
  ReadOptions options;
  options.strict = true;  // a dropped vertex would shift every face index after it
  std::istringstream vertex_pass(bytes);
  const ReadResult vertices = read_cloud(vertex_pass, format, name, options);
  TriangleMesh mesh;
  mesh.vertices.reserve(vertices.cloud.size());
  for (std::size_t i = 0; i < vertices.cloud.size(); ++i) mesh.vertices.push_back(vertices.cloud.world(i));
  std::istringstream face_pass(bytes);
  FaceParser parser(name, mesh.vertices.size(), mesh);
  if (format == CloudFormat::off) {
    read_off_faces(face_pass, name, parser, mesh.vertices.size());
  } else {
    read_obj_faces(face_pass, name, parser);
  }
  if (mesh.triangles.empty()) throw Error(name + ": the file has no faces");
  return mesh;
}

TriangleMesh read_triangle_mesh(const std::string& path) {
  const CloudFormat format = format_for_path(path);
  if (format != CloudFormat::off && format != CloudFormat::obj)
    throw Error(path + ": meshes are read from OFF or OBJ files");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  return read_triangle_mesh(in, format, path);
}

}  // namespace cloudcurves
