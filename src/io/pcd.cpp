// PCD header parsing (the data is read in pcd_reader.cpp, written in pcd_writer.cpp).
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>
#include <string_view>

#include "pcd_header.h"
#include "text_reader.h"

namespace cloudcurves::io_detail {

namespace {

// A header line longer than this is not a header: stops a binary blob being read as one line.
constexpr std::size_t kMaxHeaderLine = 1 << 16;

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::toupper(static_cast<unsigned char>(x)) == std::toupper(static_cast<unsigned char>(y));
         });
}

bool parse_uint(std::string_view s, std::uint64_t& v) {
  const char* last = s.data() + s.size();
  const auto r = std::from_chars(s.data(), last, v);
  return !s.empty() && r.ec == std::errc() && r.ptr == last;
}

std::string_view trim_blanks(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t b = i;
    while (i < line.size() && !blank(line[i])) ++i;
    out.push_back(line.substr(b, i - b));
  }
  return out;
}

}  // namespace

const char* pcd_data_name(PcdData data) {
  switch (data) {
    case PcdData::ascii: return "ascii";
    case PcdData::binary: return "binary";
    case PcdData::binary_compressed: return "binary_compressed";
  }
  return "?";
}

PcdHeader read_pcd_header(std::istream& in, const std::string& name) {
  PcdHeader h;
  std::streambuf& buf = *in.rdbuf();
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& what) { return Error(name + ": line " + std::to_string(line_no) + ": " + what); };
  // Next line without "\n" / "\r\n"; false at end of input.
  auto next_line = [&]() {
    using traits = std::char_traits<char>;
    line.clear();
    bool any = false;
    for (;;) {
      const auto c = buf.sbumpc();
      if (traits::eq_int_type(c, traits::eof())) break;
      any = true;
      ++h.bytes;
      if (c == '\n') break;
      if (line.size() == kMaxHeaderLine) {
        ++line_no;
        throw fail("header line longer than " + std::to_string(kMaxHeaderLine) + " bytes (not a PCD header)");
      }
      line.push_back(traits::to_char_type(c));
    }
    if (!any) return false;
    ++line_no;
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    return true;
  };

  enum Key { version, fields, size, type, count, width, height, viewpoint, points, data, n_keys };
  const char* key_names[n_keys] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                   "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::size_t seen[n_keys] = {};
  std::uint64_t declared_points = 0;

  // Checks a per-field list (SIZE, TYPE, COUNT) against FIELDS.
  auto expect_per_field = [&](const std::vector<std::string_view>& t, const char* key) {
    if (!seen[fields]) throw fail(std::string(key) + " before FIELDS");
    if (t.size() - 1 != h.fields.size())
      throw fail(std::string(key) + " has " + std::to_string(t.size() - 1) + " entries for " +
                 std::to_string(h.fields.size()) + " fields");
  };

  while (!seen[data]) {
    if (!next_line())
      throw Error(name + ": line " + std::to_string(std::max<std::size_t>(line_no, 1)) +
                  ": file ends before the DATA line (not a PCD file?)");
    const std::string_view trimmed = trim_blanks(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    const std::vector<std::string_view> t = split(trimmed);
    int key = -1;
    for (int k = 0; k < n_keys; ++k)
      if (iequals(t[0], key_names[k])) key = k;
    if (key < 0) throw fail("unknown header key " + quoted_text(t[0], 40) + " (not a PCD file?)");
    if (seen[key]) throw fail(std::string(key_names[key]) + " given twice (first on line " + std::to_string(seen[key]) + ")");
    seen[key] = line_no;
    if (key != fields && key != size && key != type && key != count && key != viewpoint && key != version &&
        t.size() != 2)
      throw fail(std::string("expected '") + key_names[key] + " <value>'");
    std::uint64_t value = 0;
    switch (key) {
      case version: break;
      case fields:
        if (t.size() < 2) throw fail("FIELDS names no field");
        if (t.size() - 1 > kPcdMaxValues) throw fail("more than " + std::to_string(kPcdMaxValues) + " fields");
        for (std::size_t i = 1; i < t.size(); ++i) {
          PcdField f;
          f.name = std::string(t[i]);
          if (f.name != "_")
            for (const auto& g : h.fields)
              if (g.name == f.name) throw fail("field '" + f.name + "' declared twice");
          h.fields.push_back(std::move(f));
        }
        break;
      case size:
        expect_per_field(t, "SIZE");
        for (std::size_t i = 1; i < t.size(); ++i) {
          if (!parse_uint(t[i], value) || (value != 1 && value != 2 && value != 4 && value != 8))
            throw fail("SIZE " + quoted_text(t[i], 20) + " of field '" + h.fields[i - 1].name +
                       "' is not 1, 2, 4 or 8");
          h.fields[i - 1].size = static_cast<std::size_t>(value);
        }
        break;
      case type:
        expect_per_field(t, "TYPE");
        for (std::size_t i = 1; i < t.size(); ++i) {
          const std::string_view s = t[i];
          if (s.size() != 1 || (s[0] != 'I' && s[0] != 'U' && s[0] != 'F'))
            throw fail("TYPE " + quoted_text(s, 20) + " of field '" + h.fields[i - 1].name +
                       "' is not I, U or F");
          h.fields[i - 1].type = s[0];
        }
        break;
      case count:
        expect_per_field(t, "COUNT");
        for (std::size_t i = 1; i < t.size(); ++i) {
          if (!parse_uint(t[i], value) || value == 0 || value > kPcdMaxValues)
            throw fail("COUNT " + quoted_text(t[i], 20) + " of field '" + h.fields[i - 1].name +
                       "' is not in 1.." + std::to_string(kPcdMaxValues));
          h.fields[i - 1].count = static_cast<std::size_t>(value);
        }
        break;
      case width:
      case height:
      case points:
        if (!parse_uint(t[1], value))
          throw fail(std::string(key_names[key]) + " " + quoted_text(t[1], 20) + " is not a non-negative integer");
        (key == width ? h.width : key == height ? h.height : declared_points) = value;
        break;
      case viewpoint: {
        if (t.size() != 8) throw fail("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
        double v;
        for (std::size_t i = 1; i < t.size(); ++i)
          if (!parse_double(t[i], v)) throw fail("VIEWPOINT value " + quoted_text(t[i], 20) + " is not a number");
        break;  // the sensor pose; points are already in the cloud's frame
      }
      case data:
        if (iequals(t[1], "ascii")) h.data = PcdData::ascii;
        else if (iequals(t[1], "binary")) h.data = PcdData::binary;
        else if (iequals(t[1], "binary_compressed")) h.data = PcdData::binary_compressed;
        else throw fail("unknown DATA " + quoted_text(t[1], 40) + " (expected ascii, binary or binary_compressed)");
        break;
    }
  }

  if (!seen[fields]) throw fail("the header has no FIELDS line");
  if (!seen[size]) throw fail("the header has no SIZE line");
  // v0.6 files have no TYPE: every field is a float then.
  for (const auto& f : h.fields)
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      throw fail("field '" + f.name + "' has TYPE F with SIZE " + std::to_string(f.size) + " (only 4 and 8)");
  if (!seen[width] && !seen[points]) throw fail("the header has neither WIDTH nor POINTS");
  if (!seen[width]) h.width = declared_points;
  if (h.height != 0 && h.width > std::numeric_limits<std::uint64_t>::max() / h.height) {
    line_no = std::max(seen[width], seen[height]);
    throw fail("WIDTH * HEIGHT = " + std::to_string(h.width) + " * " + std::to_string(h.height) + " overflows 64 bits");
  }
  h.points = h.width * h.height;
  if (seen[points] && declared_points != h.points) {
    line_no = seen[points];
    throw fail("POINTS " + std::to_string(declared_points) + " is not WIDTH * HEIGHT = " + std::to_string(h.width) +
               " * " + std::to_string(h.height));
  }
  std::size_t offset = 0, values = 0;
  for (auto& f : h.fields) {
    f.offset = offset;
    offset += f.bytes();
    values += f.count;
  }
  if (values > kPcdMaxValues) throw fail("more than " + std::to_string(kPcdMaxValues) + " values per point");
  h.fields_line = seen[fields];
  h.record_bytes = offset;
  h.values = values;
  h.lines = line_no;
  return h;
}

}  // namespace cloudcurves::io_detail
