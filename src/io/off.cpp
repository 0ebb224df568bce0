// OFF (Geomview's Object File Format) vertices: OFF, COFF, NOFF, NCOFF/CNOFF and STOFF variants,
// counts on their own line or on the header line. Faces are counted, not parsed.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <vector>

#include "cloud_builder.h"
#include "readers.h"
#include "text_reader.h"
#include "world_coordinates.h"

namespace cloudcurves::io_detail {

namespace {

constexpr std::size_t kMaxValues = 32;  // a vertex line holds at most 3 + 3 + 4 + 2 values

// What the header keyword ([ST][C][N]OFF in any order of C and N) says each vertex line holds.
struct OffKind {
  bool texture = false, colour = false, normal = false;
};

class OffReader {
 public:
  OffReader(std::istream& in, const std::string& name, const ReadOptions& options)
      : name_(name), options_(options), bytes_left_(remaining_bytes(in)), reader_(in, name) {}
  ReadResult read();

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(reader_.line_number()) + ": " + what);
  }
  // The next line with something left once '#' comments are cut off; false at the end.
  bool next_content(std::string_view& content) {
    std::string_view line;
    while (reader_.next(line)) {
      const std::size_t hash = line.find('#');
      content = trim(hash == std::string_view::npos ? line : line.substr(0, hash));
      if (!content.empty()) return true;
    }
    return false;
  }
  OffKind parse_keyword(std::string_view keyword) const;
  std::size_t parse_count(std::string_view token, const char* what) const;
  [[noreturn]] void fail_token(std::string_view content) const;

  const std::string& name_;
  const ReadOptions& options_;
  std::optional<std::size_t> bytes_left_;
  TextReader reader_;
};

OffKind OffReader::parse_keyword(std::string_view keyword) const {
  const std::string shown(keyword.substr(0, 40));
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
    fail("missing OFF header: the file starts with '" + shown + "'");
  std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  OffKind kind;
  if (prefix.substr(0, 2) == "ST") {
    kind.texture = true;
    prefix.remove_prefix(2);
  }
  for (char c : prefix) {
    bool& flag = c == 'C' ? kind.colour : kind.normal;
    if ((c != 'C' && c != 'N') || flag) {
      if (c == '4' || c == 'n') fail("'" + shown + "': OFF of other than 3 dimensions is not supported");
      fail("'" + shown + "' is not an OFF header (expected OFF, COFF, NOFF, NCOFF, CNOFF, STOFF)");
    }
    flag = true;
  }
  return kind;
}

std::size_t OffReader::parse_count(std::string_view token, const char* what) const {
  unsigned long long value = 0;
  if (!is_unsigned_integer(token)) fail(std::string("bad ") + what + " count " + quoted_text(token, 40));
  if (token.front() == '+') token.remove_prefix(1);
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec != std::errc() || value > 0xFFFFFFFFull)
    fail(std::string(what) + " count " + quoted_text(token, 40) + " is out of range");
  return static_cast<std::size_t>(value);
}

void OffReader::fail_token(std::string_view content) const {
  std::string_view tokens[kMaxValues];
  const std::size_t n = split_tokens(content, '\0', tokens, kMaxValues);
  double ignored;
  for (std::size_t i = 0; i < n; ++i)
    if (!parse_double(tokens[i], ignored))
      fail(quoted_text(tokens[i], 64) + " is not a number (value " + std::to_string(i + 1) + ")");
  fail("more than " + std::to_string(kMaxValues) + " values on a vertex line");
}

ReadResult OffReader::read() {
  ReadResult result;
  result.report.format = CloudFormat::off;
  result.report.encoding = "ascii";
  std::string_view content;
  if (!next_content(content)) throw Error(name_ + ": missing OFF header: the file is empty");
  std::string_view tokens[8];
  std::size_t n = split_tokens(content, '\0', tokens, 8);
  const OffKind kind = parse_keyword(tokens[0]);
  const std::string keyword(tokens[0]);  // tokens point into the reader's buffer
  if (n > 1 && tokens[1] == "BINARY") fail("binary OFF is not supported");
  std::size_t first = 1;
  if (n == 1) {  // the counts are on the next line
    if (!next_content(content)) fail("missing the counts line (vertices faces edges)");
    n = split_tokens(content, '\0', tokens, 8);
    first = 0;
  }
  if (n - first < 2 || n - first > 3)
    fail("expected the counts 'vertices faces edges', found " + quoted_text(content, 80));
  const std::size_t nv = parse_count(tokens[first], "vertex");
  const std::size_t nf = parse_count(tokens[first + 1], "face");
  if (n - first == 3) parse_count(tokens[first + 2], "edge");

  std::vector<Column> columns = {{Role::x, "x"}, {Role::y, "y"}, {Role::z, "z"}};
  if (kind.normal) columns.insert(columns.end(), {{Role::nx, "nx"}, {Role::ny, "ny"}, {Role::nz, "nz"}});
  if (kind.colour) columns.insert(columns.end(), {{Role::red, "red"}, {Role::green, "green"}, {Role::blue, "blue"}});
  const std::size_t base = kind.normal ? 6 : 3;
  const std::size_t needed = base + (kind.colour ? 3 : 0) + (kind.texture ? 2 : 0);
  CloudBuilder builder(std::move(columns), name_, options_, Written::text);
  // A count that lies is capped by what the bytes left can hold (a vertex takes at least 6).
  builder.reserve(std::min(nv, bytes_left_ ? *bytes_left_ / 6 + 1 : std::size_t(1) << 20));

  double values[kMaxValues + 1];
  bool warned_extra = false;
  for (std::size_t i = 0; i < nv; ++i) {
    if (!next_content(content))
      fail("the file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    const std::size_t got = parse_numbers(content, '\0', values, kMaxValues);
    if (got == kNotNumbers || got > kMaxValues) fail_token(content);
    if (got < needed)
      fail("a vertex line of " + keyword + " needs " + std::to_string(needed) + " values, found " +
           std::to_string(got));
    const std::size_t colours = kind.colour ? (got - base - (kind.texture ? 2 : 0) >= 4 ? 4 : 3) : 0;
    if (got > needed + (colours == 4 ? 1 : 0) && !warned_extra) {
      warned_extra = true;
      result.report.warnings.push_back(name_ + ": line " + std::to_string(reader_.line_number()) + ": " +
                                       std::to_string(got) + " values on a vertex line, more than " + keyword +
                                       " declares; the extra ones are ignored");
    }
    if (kind.colour) {
      // Integer components are 0..255 (MeshLab), any other spelling is a float in 0..1 (Geomview).
      std::string_view parts[kMaxValues];
      split_tokens(content, '\0', parts, kMaxValues);
      bool integers = true;
      for (std::size_t c = base; c < base + colours; ++c) integers &= is_unsigned_integer(parts[c]);
      if (!integers)
        for (std::size_t c = base; c < base + 3; ++c) values[c] *= 255;
    }
    builder.add(values, "line", reader_.line_number());
  }

  std::size_t faces = 0;
  while (faces < nf && next_content(content)) ++faces;
  if (faces < nf)
    result.report.warnings.push_back(name_ + ": the header announces " + std::to_string(nf) +
                                     " faces but the file ends after " + std::to_string(faces));
  result.report.faces = faces;
  result.cloud = builder.finish(result.report);
  return result;
}

}  // namespace

ReadResult read_off(std::istream& in, const std::string& name, const ReadOptions& options) {
  return OffReader(in, name, options).read();
}

void write_off(std::ostream& out, const Cloud& cloud, const WriteOptions& options) {
  const int world = world_precision(cloud.origin.cwiseAbs().maxCoeff(), options.precision);
  std::string buffer = "OFF\n";
  append_uint(buffer, cloud.size());
  buffer += " 0 0\n";
  WorldCoordinates coordinates(cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    append_world(buffer, coordinates, i, world, ' ');
    buffer += '\n';
    flush_if_full(out, buffer);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace cloudcurves::io_detail
