// PLY header parsing (the data is read in ply_reader.cpp, written in ply_writer.cpp).
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <charconv>
#include <string_view>

#include "ply_header.h"

namespace cloudcurves::io_detail {

namespace {

// A header line longer than this is not a header: stops a binary blob being read as one line.
constexpr std::size_t kMaxHeaderLine = 1 << 16;

struct TypeName {
  const char* name;
  PlyType type;
};
constexpr TypeName kTypeNames[] = {
    {"char", PlyType::int8},     {"uchar", PlyType::uint8},   {"short", PlyType::int16},
    {"ushort", PlyType::uint16}, {"int", PlyType::int32},     {"uint", PlyType::uint32},
    {"float", PlyType::float32}, {"double", PlyType::float64}, {"int8", PlyType::int8},
    {"uint8", PlyType::uint8},   {"int16", PlyType::int16},   {"uint16", PlyType::uint16},
    {"int32", PlyType::int32},   {"uint32", PlyType::uint32}, {"float32", PlyType::float32},
    {"float64", PlyType::float64}};

bool parse_type(std::string_view s, PlyType& type) {
  for (const auto& t : kTypeNames)
    if (s == t.name) {
      type = t.type;
      return true;
    }
  return false;
}

// Splits on blanks; at most `max` tokens, returns the count (max + 1 means "more than max").
std::size_t tokens_of(std::string_view line, std::string_view* out, std::size_t max) {
  std::size_t n = 0, i = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t b = i;
    while (i < line.size() && !blank(line[i])) ++i;
    if (n == max) return max + 1;
    out[n++] = line.substr(b, i - b);
  }
  return n;
}

class HeaderLines {
 public:
  HeaderLines(std::istream& in, const std::string& name) : buf_(*in.rdbuf()), name_(name) {}

  // Next line without its "\n" / "\r\n"; false at end of input.
  bool next(std::string& line) {
    line.clear();
    using traits = std::char_traits<char>;
    for (;;) {
      const traits::int_type c = buf_.sbumpc();
      if (traits::eq_int_type(c, traits::eof())) {
        if (line.empty()) return false;
        break;
      }
      ++bytes_;
      if (c == '\n') break;
      if (line.size() == kMaxHeaderLine)
        throw Error(name_ + ": line " + std::to_string(lines_ + 1) + ": header line longer than " +
                    std::to_string(kMaxHeaderLine) + " bytes (not a PLY header)");
      line.push_back(traits::to_char_type(c));
    }
    ++lines_;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    return true;
  }
  std::size_t lines() const { return lines_; }
  std::size_t bytes() const { return bytes_; }

 private:
  std::streambuf& buf_;
  const std::string& name_;
  std::size_t lines_ = 0, bytes_ = 0;
};

}  // namespace

bool PlyElement::has_lists() const {
  for (const auto& p : properties)
    if (p.is_list) return true;
  return false;
}

std::size_t PlyElement::min_record_bytes() const {
  std::size_t bytes = 0;
  for (const auto& p : properties) bytes += ply_type_size(p.is_list ? p.count_type : p.type);
  return bytes;
}

const char* ply_encoding_name(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::ascii: return "ascii";
    case PlyEncoding::binary_little_endian: return "binary_little_endian";
    case PlyEncoding::binary_big_endian: return "binary_big_endian";
  }
  return "?";
}

PlyHeader read_ply_header(std::istream& in, const std::string& name) {
  PlyHeader header;
  HeaderLines lines(in, name);
  std::string line;
  auto fail = [&](const std::string& what) -> Error {
    return Error(name + ": line " + std::to_string(lines.lines()) + ": " + what);
  };

  if (!lines.next(line) || line != "ply") {
    if (lines.lines() == 0) throw Error(name + ": line 1: empty file, not a PLY file (missing 'ply' magic)");
    throw fail("not a PLY file (missing 'ply' magic on the first line)");
  }
  bool have_format = false, done = false;
  std::string_view tok[8];
  while (!done) {
    if (!lines.next(line))
      throw Error(name + ": line " + std::to_string(lines.lines()) + ": file ends before 'end_header'");
    const std::size_t n = tokens_of(line, tok, 7);
    if (n == 0) continue;  // a blank line carries nothing
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (n != 1) throw fail("unexpected text after 'end_header'");
      done = true;
    } else if (key == "format") {
      if (have_format) throw fail("second 'format' line");
      if (n != 3) throw fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (tok[1] == "ascii") header.encoding = PlyEncoding::ascii;
      else if (tok[1] == "binary_little_endian") header.encoding = PlyEncoding::binary_little_endian;
      else if (tok[1] == "binary_big_endian") header.encoding = PlyEncoding::binary_big_endian;
      else throw fail("unknown format " + quoted_text(tok[1]));
      have_format = true;
    } else if (key == "element") {
      if (n != 3) throw fail("expected 'element <name> <count>'");
      PlyElement element;
      element.name = std::string(tok[1]);
      element.line = lines.lines();
      const char* first = tok[2].data();
      const char* last = first + tok[2].size();
      const auto r = std::from_chars(first, last, element.count);
      if (r.ec != std::errc() || r.ptr != last)
        throw fail("element count " + quoted_text(tok[2]) + " is not a non-negative integer");
      for (const auto& e : header.elements)
        if (e.name == element.name) throw fail("element '" + element.name + "' declared twice");
      header.elements.push_back(std::move(element));
    } else if (key == "property") {
      if (header.elements.empty()) throw fail("'property' before any 'element'");
      PlyElement& element = header.elements.back();
      PlyProperty p;
      p.line = lines.lines();
      if (n >= 2 && tok[1] == "list") {
        if (n != 5) throw fail("expected 'property list <count type> <item type> <name>'");
        if (!parse_type(tok[2], p.count_type)) throw fail("unknown type " + quoted_text(tok[2]));
        if (ply_type_is_float(p.count_type)) throw fail("list count type " + quoted_text(tok[2]) + " is not an integer type");
        if (!parse_type(tok[3], p.type)) throw fail("unknown type " + quoted_text(tok[3]));
        p.is_list = true;
        p.name = std::string(tok[4]);
      } else {
        if (n != 3) throw fail("expected 'property <type> <name>'");
        if (!parse_type(tok[1], p.type)) throw fail("unknown type " + quoted_text(tok[1]));
        p.name = std::string(tok[2]);
      }
      for (const auto& q : element.properties)
        if (q.name == p.name)
          throw fail("property '" + p.name + "' declared twice in element '" + element.name + "' (first on line " +
                     std::to_string(q.line) + ")");
      if (element.properties.size() == kPlyMaxProperties)
        throw fail("more than " + std::to_string(kPlyMaxProperties) + " properties in element '" + element.name + "'");
      element.properties.push_back(std::move(p));
    } else {
      throw fail("unknown header keyword " + quoted_text(key));
    }
  }
  if (!have_format) throw fail("header has no 'format' line");
  header.lines = lines.lines();
  header.bytes = lines.bytes();
  return header;
}

}  // namespace cloudcurves::io_detail
