// Polylines as OBJ 'v' + 'l' records and as PLY vertex + edge elements (what CloudCompare and
// MeshLab read). The PLY reader here is deliberately small and separate from the cloud reader:
// it reads what write_polylines writes and simple ascii/binary vertex + edge files.
#include <cloudcurves/io/polyline_io.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>

#include "atomic_file.h"
#include "text_reader.h"

namespace cloudcurves {

namespace {

using io_detail::append_double;
using io_detail::append_uint;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Appends the bytes of `value` in little-endian order.
template <typename T>
void append_le(std::string& buffer, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (!host_is_little_endian()) std::reverse(bytes, bytes + sizeof(T));
  buffer.append(bytes, sizeof(T));
}

void write_obj_polylines(std::ostream& out, const std::vector<Polyline>& polylines, std::size_t vertices) {
  std::string buffer = "# cloudcurves polylines: ";
  append_uint(buffer, polylines.size());
  buffer += " polylines, ";
  append_uint(buffer, vertices);
  buffer += " vertices\n";
  for (const auto& line : polylines)
    for (const auto& p : line.points) {
      buffer += "v ";
      for (int k = 0; k < 3; ++k) {
        if (k > 0) buffer += ' ';
        append_double(buffer, p[k], 0);  // shortest text that reads back exactly
      }
      buffer += '\n';
      io_detail::flush_if_full(out, buffer);
    }
  std::size_t next = 1;
  for (const auto& line : polylines) {
    buffer += 'l';
    const std::size_t first = next;
    for (std::size_t j = 0; j < line.points.size(); ++j) {
      buffer += ' ';
      append_uint(buffer, next++);
    }
    if (line.closed) {
      buffer += ' ';
      append_uint(buffer, first);
    }
    buffer += '\n';
    io_detail::flush_if_full(out, buffer);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

void write_ply_polylines(std::ostream& out, const std::vector<Polyline>& polylines, std::size_t vertices) {
  std::size_t edges = 0;
  for (const auto& line : polylines) edges += line.points.size() - (line.closed ? 0 : 1);
  std::string buffer =
      "ply\nformat binary_little_endian 1.0\ncomment cloudcurves polylines: " + std::to_string(polylines.size()) +
      " polylines\nelement vertex " + std::to_string(vertices) +
      "\nproperty double x\nproperty double y\nproperty double z\nelement edge " + std::to_string(edges) +
      "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (const auto& line : polylines)
    for (const auto& p : line.points) {
      for (int k = 0; k < 3; ++k) append_le(buffer, p[k]);
      io_detail::flush_if_full(out, buffer);
    }
  std::int32_t first = 0;
  for (const auto& line : polylines) {
    for (std::size_t j = 0; j + 1 < line.points.size(); ++j) {
      append_le(buffer, static_cast<std::int32_t>(first + j));
      append_le(buffer, static_cast<std::int32_t>(first + j + 1));
      io_detail::flush_if_full(out, buffer);
    }
    if (line.closed) {
      append_le(buffer, static_cast<std::int32_t>(first + line.points.size() - 1));
      append_le(buffer, first);
    }
    first += static_cast<std::int32_t>(line.points.size());
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

// ---- reading OBJ ----

std::vector<Polyline> read_obj_polylines(std::istream& in, const std::string& path) {
  io_detail::TextReader reader(in, path);
  auto fail = [&](const std::string& what) {
    throw Error(path + ": line " + std::to_string(reader.line_number()) + ": " + what);
  };
  struct Record {
    std::vector<long long> indices;  // 0-based, not yet checked against the vertex count
    std::size_t line;
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Record> records;
  std::vector<std::string_view> tokens(64);
  std::string_view line;
  while (reader.next(line)) {
    std::size_t n = io_detail::split_tokens(line, '\0', tokens.data(), tokens.size());
    while (n == tokens.size()) {  // a long 'l' record
      tokens.resize(tokens.size() * 2);
      n = io_detail::split_tokens(line, '\0', tokens.data(), tokens.size());
    }
    if (n == 0) continue;
    if (tokens[0] == "v") {
      if (n < 4) fail("a 'v' record needs x y z");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k)
        if (!io_detail::parse_double(tokens[k + 1], p[k]))
          fail(quoted_text(tokens[k + 1], 64) + " in a 'v' record is not a number");
      vertices.push_back(p);
    } else if (tokens[0] == "l") {
      if (n < 3) fail("an 'l' record needs at least 2 vertices");
      Record record{{}, reader.line_number()};
      for (std::size_t t = 1; t < n; ++t) {
        const std::string_view token = tokens[t].substr(0, tokens[t].find('/'));  // "v/vt"
        long long index = 0;
        const auto result = std::from_chars(token.data(), token.data() + token.size(), index);
        if (token.empty() || result.ec != std::errc() || result.ptr != token.data() + token.size() || index == 0)
          fail(quoted_text(tokens[t], 64) + " is not a vertex index");
        // Negative indices count back from the last vertex defined so far.
        if (index < 0) {
          index += static_cast<long long>(vertices.size());
          if (index < 0) fail("relative index " + std::string(token) + " points before the first vertex");
        } else {
          --index;
        }
        record.indices.push_back(index);
      }
      records.push_back(std::move(record));
    }
  }
  std::vector<Polyline> polylines;
  for (const auto& record : records) {
    Polyline polyline;
    for (long long index : record.indices) {
      if (index >= static_cast<long long>(vertices.size()))
        throw Error(path + ": line " + std::to_string(record.line) + ": vertex index " + std::to_string(index + 1) +
                    " is beyond the " + std::to_string(vertices.size()) + " vertices of the file");
      polyline.points.push_back(vertices[static_cast<std::size_t>(index)]);
    }
    polylines.push_back(std::move(polyline));
  }
  return polylines;
}

// ---- reading PLY ----

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

bool type_from_name(const std::string& name, Type& type) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::i8},     {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16},   {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},     {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32},   {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [n, t] : names)
    if (name == n) {
      type = t;
      return true;
    }
  return false;
}

std::size_t type_size(Type type) {
  switch (type) {
    case Type::i8: case Type::u8: return 1;
    case Type::i16: case Type::u16: return 2;
    case Type::i32: case Type::u32: case Type::f32: return 4;
    case Type::f64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Type type = Type::f32;
  bool list = false;
  Type count_type = Type::u8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

// Values of the body, in order, either from ascii tokens or from binary bytes.
class PlyBody {
 public:
  virtual ~PlyBody() = default;
  // The next value of `type`; throws Error naming the place of the fault.
  virtual double next(Type type, const char* element, std::size_t record) = 0;
  virtual std::string where() const = 0;
};

class BinaryBody : public PlyBody {
 public:
  BinaryBody(std::istream& in, std::size_t header_bytes, bool big_endian, const std::string& path)
      : path_(path), base_(header_bytes), swap_(big_endian == host_is_little_endian()) {
    data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  double next(Type type, const char* element, std::size_t record) override {
    const std::size_t size = type_size(type);
    if (data_.size() - pos_ < size)
      throw Error(path_ + ": byte " + std::to_string(base_ + pos_) + ": unexpected end of file in element '" + element +
                  "' (record " + std::to_string(record + 1) + ")");
    char bytes[8];
    std::memcpy(bytes, data_.data() + pos_, size);
    if (swap_) std::reverse(bytes, bytes + size);
    pos_ += size;
    switch (type) {
      case Type::i8: return load<std::int8_t>(bytes);
      case Type::u8: return load<std::uint8_t>(bytes);
      case Type::i16: return load<std::int16_t>(bytes);
      case Type::u16: return load<std::uint16_t>(bytes);
      case Type::i32: return load<std::int32_t>(bytes);
      case Type::u32: return load<std::uint32_t>(bytes);
      case Type::f32: return load<float>(bytes);
      case Type::f64: return load<double>(bytes);
    }
    return 0;
  }
  std::string where() const override { return "byte " + std::to_string(base_ + pos_); }

 private:
  template <typename T>
  static double load(const char* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return static_cast<double>(value);
  }
  const std::string& path_;
  std::size_t base_, pos_ = 0;
  bool swap_;
  std::vector<char> data_;
};

class AsciiBody : public PlyBody {
 public:
  AsciiBody(std::istream& in, std::size_t header_lines, const std::string& path)
      : reader_(in, path, header_lines), path_(path), header_lines_(header_lines) {}
  double next(Type type, const char* element, std::size_t record) override {
    while (index_ == tokens_.size()) {
      std::string_view line;
      if (!reader_.next(line))
        throw Error(path_ + ": line " + std::to_string(line_number()) + ": unexpected end of file in element '" +
                    element + "' (record " + std::to_string(record + 1) + ")");
      tokens_.resize(std::max<std::size_t>(tokens_.capacity(), 16));
      std::size_t n;
      while ((n = io_detail::split_tokens(line, '\0', tokens_.data(), tokens_.size())) == tokens_.size())
        tokens_.resize(tokens_.size() * 2);
      tokens_.resize(n);
      index_ = 0;
    }
    double value = 0;
    const std::string_view token = tokens_[index_++];
    if (!io_detail::parse_double(token, value))
      throw Error(path_ + ": line " + std::to_string(line_number()) + ": '" + std::string(token.substr(0, 64)) +
                  "' is not a number");
    if (type != Type::f32 && type != Type::f64 && value != std::floor(value))
      throw Error(path_ + ": line " + std::to_string(line_number()) + ": '" + std::string(token.substr(0, 64)) +
                  "' is not an integer");
    return value;
  }
  std::string where() const override { return "line " + std::to_string(line_number()); }

 private:
  std::size_t line_number() const { return header_lines_ + reader_.line_number(); }
  io_detail::TextReader reader_;
  const std::string& path_;
  std::size_t header_lines_;
  std::vector<std::string_view> tokens_;
  std::size_t index_ = 0;
};

std::vector<Polyline> read_ply_polylines(std::istream& in, const std::string& path) {
  std::vector<Element> elements;
  std::string format;
  std::size_t line_number = 0, header_bytes = 0;
  auto fail = [&](const std::string& what) {
    throw Error(path + ": line " + std::to_string(line_number) + ": " + what);
  };
  std::string line;
  for (;;) {
    if (!std::getline(in, line)) fail("the PLY header has no end_header");
    ++line_number;
    header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> words;
    std::string_view tokens[8];
    const std::size_t n = io_detail::split_tokens(line, '\0', tokens, 8);
    for (std::size_t i = 0; i < n; ++i) words.emplace_back(tokens[i]);
    if (line_number == 1) {
      if (n != 1 || words[0] != "ply") fail("not a PLY file (the first line is not 'ply')");
      continue;
    }
    if (n == 0 || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "end_header") break;
    if (words[0] == "format") {
      if (n < 2 || (words[1] != "ascii" && words[1] != "binary_little_endian" && words[1] != "binary_big_endian"))
        fail("unknown PLY format '" + (n < 2 ? std::string() : words[1]) + "'");
      format = words[1];
    } else if (words[0] == "element") {
      unsigned long long count = 0;
      if (n != 3 || std::from_chars(words[2].data(), words[2].data() + words[2].size(), count).ec != std::errc() ||
          count > std::numeric_limits<std::uint32_t>::max())
        fail("bad element line '" + line.substr(0, 80) + "'");
      elements.push_back({words[1], static_cast<std::size_t>(count), {}});
    } else if (words[0] == "property") {
      if (elements.empty()) fail("a property before any element");
      Property p;
      const bool list = n >= 2 && words[1] == "list";
      if (list ? (n != 5 || !type_from_name(words[2], p.count_type) || !type_from_name(words[3], p.type))
               : (n != 3 || !type_from_name(words[1], p.type)))
        fail("bad property line '" + line.substr(0, 80) + "'");
      p.list = list;
      p.name = words[n - 1];
      elements.back().properties.push_back(p);
    } else {
      fail("unexpected header line '" + line.substr(0, 80) + "'");
    }
  }
  if (format.empty()) fail("the PLY header has no format line");

  std::unique_ptr<PlyBody> body;
  if (format == "ascii") body = std::make_unique<AsciiBody>(in, line_number, path);
  else body = std::make_unique<BinaryBody>(in, header_bytes, format == "binary_big_endian", path);

  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::pair<double, double>> edges;
  std::string edges_at;
  bool have_vertices = false;
  for (const auto& element : elements) {
    int slot[3] = {-1, -1, -1};  // x y z, or vertex1 vertex2
    const bool is_vertex = element.name == "vertex", is_edge = element.name == "edge";
    const char* wanted[3] = {"x", "y", "z"};
    if (is_edge) wanted[0] = "vertex1", wanted[1] = "vertex2", wanted[2] = nullptr;
    if (is_vertex || is_edge) {
      for (int k = 0; k < 3 && wanted[k]; ++k)
        for (std::size_t i = 0; i < element.properties.size(); ++i)
          if (element.properties[i].name == wanted[k] && !element.properties[i].list) slot[k] = static_cast<int>(i);
      if (slot[0] < 0 || slot[1] < 0 || (is_vertex && slot[2] < 0))
        throw Error(path + ": element '" + element.name + "' lacks " + (is_vertex ? "x, y or z" : "vertex1 or vertex2"));
      if (is_vertex) have_vertices = true;
      if (is_edge) edges_at = body->where();
    }
    if (element.properties.empty()) continue;  // nothing to read, however large its count
    double values[3] = {0, 0, 0};
    for (std::size_t r = 0; r < element.count; ++r) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        const Property& p = element.properties[i];
        if (p.list) {
          const double count = body->next(p.count_type, element.name.c_str(), r);
          if (!(count >= 0) || count > 1e6)
            throw Error(path + ": " + body->where() + ": bad list length " + std::to_string(count));
          for (std::size_t k = 0; k < static_cast<std::size_t>(count); ++k) body->next(p.type, element.name.c_str(), r);
          continue;
        }
        const double v = body->next(p.type, element.name.c_str(), r);
        for (int k = 0; k < 3; ++k)
          if (slot[k] == static_cast<int>(i)) values[k] = v;
      }
      if (is_vertex) vertices.emplace_back(values[0], values[1], values[2]);
      if (is_edge) edges.emplace_back(values[0], values[1]);
    }
  }
  if (!have_vertices) throw Error(path + ": the PLY file has no vertex element");

  // Chains: an edge starting where the previous one ended continues its polyline.
  std::vector<Polyline> polylines;
  double previous_end = -1;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    for (double v : {a, b})
      if (!(v >= 0 && v < static_cast<double>(vertices.size())) || v != std::floor(v))
        throw Error(path + ": edge " + std::to_string(e) + " (element starting at " + edges_at + ") refers to vertex " +
                    std::to_string(static_cast<long long>(v)) + " of " + std::to_string(vertices.size()));
    if (polylines.empty() || a != previous_end) polylines.push_back({{vertices[static_cast<std::size_t>(a)]}});
    polylines.back().points.push_back(vertices[static_cast<std::size_t>(b)]);
    previous_end = b;
  }
  return polylines;
}

// The checks of write_polylines, before anything is written; the vertex count.
std::size_t checked_vertices(const std::string& path, const std::string& ext, const std::vector<Polyline>& polylines) {
  if (ext != ".obj" && ext != ".ply")
    throw Error("write_polylines: " + path + ": unknown polyline extension '" + ext + "' (expected .obj or .ply)");
  std::size_t vertices = 0;
  for (std::size_t i = 0; i < polylines.size(); ++i) {
    const auto& points = polylines[i].points;
    if (points.size() < 2)
      throw Error("write_polylines: " + path + ": polyline " + std::to_string(i) + " has " +
                  std::to_string(points.size()) + " point(s); at least 2 are needed");
    for (std::size_t j = 0; j < points.size(); ++j)
      if (!points[j].allFinite())
        throw Error("write_polylines: " + path + ": polyline " + std::to_string(i) + ", point " + std::to_string(j) +
                    " has a non-finite coordinate");
    vertices += points.size();
  }
  if (ext == ".ply" && vertices > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error("write_polylines: " + path + ": " + std::to_string(vertices) + " vertices exceed PLY int indices");
  return vertices;
}

void write_checked(std::ostream& out, const std::string& ext, const std::vector<Polyline>& polylines,
                   std::size_t vertices) {
  if (ext == ".obj") write_obj_polylines(out, polylines, vertices);
  else write_ply_polylines(out, polylines, vertices);
}

}  // namespace

void write_polylines(const std::string& path, const std::vector<Polyline>& polylines) {
  const std::string ext = lower_extension(path);
  const std::size_t vertices = checked_vertices(path, ext, polylines);
  io_detail::AtomicFile file(path);
  write_checked(file.stream(), ext, polylines, vertices);
  file.commit();
}

void write_polylines(std::ostream& out, const std::string& name, const std::vector<Polyline>& polylines) {
  const std::string ext = lower_extension(name);
  write_checked(out, ext, polylines, checked_vertices(name, ext, polylines));
}

std::vector<Polyline> read_polylines(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".ply")
    throw Error("read_polylines: " + path + ": unknown polyline extension '" + ext + "' (expected .obj or .ply)");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  return ext == ".obj" ? read_obj_polylines(in, path) : read_ply_polylines(in, path);
}

}  // namespace cloudcurves
