// The XYZ family (.xyz .txt .pts .asc .csv): one reader for the ascii column files that scanners,
// CloudCompare, Leica Cyclone and spreadsheets write. The rules (header detection, column roles,
// the PTS count line) are in docs/formats.md, section "XYZ, TXT, PTS, ASC, CSV".
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

#include "cloud_builder.h"
#include "readers.h"
#include "text_reader.h"
#include "world_coordinates.h"

namespace cloudcurves::io_detail {

namespace {

constexpr std::size_t kMaxColumns = 512;           // a line with more is not a point record
constexpr std::size_t kProgressStep = 4u << 20;    // report progress every 4 MB
constexpr std::size_t kBatch = 512;                 // records handed to the builder at once

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

bool has_extension(const std::string& name, const char* ext) {
  const std::size_t n = std::char_traits<char>::length(ext);
  return name.size() >= n && lower(std::string_view(name).substr(name.size() - n)) == ext;
}

bool is_comment(std::string_view trimmed) {
  return !trimmed.empty() && (trimmed[0] == '#' || trimmed[0] == '%' || trimmed.substr(0, 2) == "//");
}

std::string_view strip_comment(std::string_view trimmed) {
  trimmed.remove_prefix(trimmed.substr(0, 2) == "//" ? 2 : 1);
  return trim(trimmed);
}

// The separator of a line: ';' when it has one (nothing else uses it; with decimal commas it is
// the only separator), else ',' when it has one (or the file is a .csv), else runs of blanks.
char separator_of(std::string_view line, bool csv) {
  if (line.find(';') != std::string_view::npos) return ';';
  if (csv || line.find(',') != std::string_view::npos) return ',';
  return '\0';
}

// Spreadsheets end rows with a separator ("1,2,3,"): that is not an empty last column.
std::string_view strip_trailing_separator(std::string_view trimmed, char separator) {
  if (separator != '\0' && !trimmed.empty() && trimmed.back() == separator) trimmed = trim(trimmed.substr(0, trimmed.size() - 1));
  return trimmed;
}

Column named(Role role, std::string name, double colour_scale = 1) { return Column{role, std::move(name), colour_scale}; }

// The role of a header name (case-insensitive); unknown names become fields of that name.
Column column_for_name(const std::string& name) {
  const std::string n = lower(name);
  if (n == "x") return named(Role::x, name);
  if (n == "y") return named(Role::y, name);
  if (n == "z") return named(Role::z, name);
  if (n == "nx" || n == "normal_x" || n == "normalx") return named(Role::nx, name);
  if (n == "ny" || n == "normal_y" || n == "normaly") return named(Role::ny, name);
  if (n == "nz" || n == "normal_z" || n == "normalz") return named(Role::nz, name);
  if (n == "r" || n == "red" || n == "diffuse_red") return named(Role::red, name);
  if (n == "g" || n == "green" || n == "diffuse_green") return named(Role::green, name);
  if (n == "b" || n == "blue" || n == "diffuse_blue") return named(Role::blue, name);
  // CloudCompare's "float colours" export: components in [0, 1].
  if (n == "rf") return named(Role::red, name, 255);
  if (n == "gf") return named(Role::green, name, 255);
  if (n == "bf") return named(Role::blue, name, 255);
  return named(Role::field, name);
}

std::string default_field_name(std::size_t column) { return "scalar" + std::to_string(column + 1); }

// A line of column names, or nothing when the line is not one: at least three tokens, none of
// them a number, x, y and z among them. Quotes around names (spreadsheets) are dropped.
std::optional<std::vector<std::string>> header_names(std::string_view trimmed) {
  const char sep = separator_of(trimmed, false);
  trimmed = strip_trailing_separator(trimmed, sep);
  std::vector<std::string_view> tokens(kMaxColumns);
  const std::size_t n = split_tokens(trimmed, sep, tokens.data(), tokens.size());
  if (n < 3) return std::nullopt;
  std::vector<std::string> names;
  bool x = false, y = false, z = false;
  for (std::size_t i = 0; i < n; ++i) {
    std::string_view t = tokens[i];
    double ignored;
    if (parse_double(t, ignored)) return std::nullopt;
    if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front()) t = trim(t.substr(1, t.size() - 2));
    names.emplace_back(t);
    const Role role = column_for_name(names.back()).role;
    x |= role == Role::x;
    y |= role == Role::y;
    z |= role == Role::z;
  }
  if (!(x && y && z)) return std::nullopt;
  return names;
}

bool starts_with_xyz(const std::vector<std::string>& names) {
  return column_for_name(names[0]).role == Role::x && column_for_name(names[1]).role == Role::y &&
         column_for_name(names[2]).role == Role::z;
}

// True when no token of the line starts like a number: a header line, not a bad data line.
bool all_words(std::string_view trimmed) {
  std::vector<std::string_view> tokens(kMaxColumns);
  const std::size_t n = split_tokens(trimmed, separator_of(trimmed, false), tokens.data(), tokens.size());
  for (std::size_t i = 0; i < n; ++i) {
    const char c = tokens[i].empty() ? '0' : tokens[i][0];
    double ignored;
    if ((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || parse_double(tokens[i], ignored)) return false;
  }
  return n > 0;
}

// An estimate that reserved far too much (a short first line) is given back.
void release_spare_capacity(Cloud& cloud) {
  auto fit = [](auto& v) {
    if (v.capacity() > v.size() + v.size() / 4 + 1024) v.shrink_to_fit();
  };
  fit(cloud.points);
  fit(cloud.normals);
  fit(cloud.colours);
  for (auto& f : cloud.fields) fit(f.values);
}

struct Header {
  std::vector<std::string> names;
  std::size_t line = 0;
  bool comment = false;  // a comment line that looks like a header
};

// A line of numbers: split, parsed, or an Error naming the first token that is not a number.
struct Row {
  std::vector<std::string_view> tokens = std::vector<std::string_view>(kMaxColumns + 1);
  std::vector<double> values = std::vector<double>(kMaxColumns + 1);
  std::size_t size = 0;
};

class XyzReader {
 public:
  XyzReader(std::istream& in, const std::string& name, const ReadOptions& options)
      : in_(in), name_(name), options_(options), reader_(in, name),
        csv_(has_extension(name, ".csv")), pts_(has_extension(name, ".pts")) {}

  ReadResult read();

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(reader_.line_number()) + ": " + what);
  }
  bool read_preamble(std::string_view& first_data);
  void split_row(std::string_view trimmed, Row& row);
  std::vector<Column> columns_for(const Row& first);
  std::vector<Column> default_columns(const Row& first, std::size_t from);
  void check_unique(const std::vector<Column>& columns) const;
  bool pts_count_line(std::string_view trimmed, std::size_t& count) const;

  std::istream& in_;
  const std::string& name_;
  const ReadOptions& options_;
  TextReader reader_;
  bool csv_, pts_;
  char sep_ = '\0';
  std::optional<Header> header_;
  std::optional<std::size_t> pts_count_;  // sum of the PTS count lines
  std::size_t first_data_line_ = 0;
  std::vector<std::string> warnings_;
};

bool XyzReader::pts_count_line(std::string_view trimmed, std::size_t& count) const {
  if (!is_unsigned_integer(trimmed)) return false;
  if (trimmed.front() == '+') trimmed.remove_prefix(1);
  unsigned long long value = 0;
  const auto result = std::from_chars(trimmed.data(), trimmed.data() + trimmed.size(), value);
  if (result.ec != std::errc()) fail("point count " + quoted_text(trimmed) + " is out of range");
  count = static_cast<std::size_t>(value);
  return true;
}

// Reads comments, the PTS count line and the header up to the first data line.
bool XyzReader::read_preamble(std::string_view& first_data) {
  bool first_content = true;
  std::string_view line;
  while (reader_.next(line)) {
    // Excel's "Unicode text" export and Notepad's "Unicode" are UTF-16: say so, not "not a number".
    if (reader_.line_number() == 1 && line.size() >= 2 &&
        ((line[0] == '\xFF' && line[1] == '\xFE') || (line[0] == '\xFE' && line[1] == '\xFF')))
      fail("UTF-16 text is not supported; save the file as ASCII or UTF-8");
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (is_comment(t)) {
      // CloudCompare writes its header as a comment: "//X,Y,Z,R,G,B". A comment is a header only
      // when it starts with x y z, so that prose ("# columns: x y z i") stays a comment.
      auto names = header_names(strip_comment(t));
      if (names && starts_with_xyz(*names)) header_ = Header{std::move(*names), reader_.line_number(), true};
      continue;
    }
    std::size_t count = 0;
    if (first_content && pts_count_line(t, count)) {  // Leica PTS: the first line is the count
      pts_count_ = count;
      first_content = false;
      continue;
    }
    first_content = false;
    if (auto names = header_names(t)) {
      header_ = Header{std::move(*names), reader_.line_number()};
      continue;
    }
    if (all_words(t)) fail("a header line must name x, y and z columns: " + quoted_text(t, 200));
    first_data = t;
    return true;
  }
  return false;
}

void XyzReader::split_row(std::string_view trimmed, Row& row) {
  trimmed = strip_trailing_separator(trimmed, sep_);
  row.size = split_tokens(trimmed, sep_, row.tokens.data(), row.tokens.size());
  for (std::size_t c = 0; c < row.size; ++c) {
    if (!parse_double(row.tokens[c], row.values[c])) {
      const std::string_view t = row.tokens[c];
      if (t.empty()) fail("column " + std::to_string(c + 1) + " is empty");
      fail(quoted_text(t, 64) + " in column " + std::to_string(c + 1) + " is not a number" +
           (sep_ == ';' && t.find(',') != std::string_view::npos ? " (decimal commas are not supported)" : ""));
    }
  }
}

// Columns without a header name: x y z; then normals (only when asked for), the PTS layouts,
// colours when the first line holds integers 0..255 there, else scalar fields.
std::vector<Column> XyzReader::default_columns(const Row& first, std::size_t from) {
  const std::size_t m = first.size;
  std::vector<Column> cols(m);
  for (std::size_t c = 0; c < m; ++c) cols[c] = named(Role::field, default_field_name(c));
  const Role xyz[3] = {Role::x, Role::y, Role::z};
  for (std::size_t c = from; c < 3 && c < m; ++c) cols[c] = named(xyz[c], std::string(1, "xyz"[c]));
  auto colour_at = [&](std::size_t c) {
    if (c + 3 > m || c < from) return false;
    for (std::size_t k = c; k < c + 3; ++k)
      if (!is_unsigned_integer(first.tokens[k]) || first.values[k] > 255) return false;
    return true;
  };
  auto set_colours = [&](std::size_t c) {
    cols[c] = named(Role::red, "red");
    cols[c + 1] = named(Role::green, "green");
    cols[c + 2] = named(Role::blue, "blue");
  };
  if (options_.xyz_normals.value_or(false)) {
    if (from <= 3) {
      cols[3] = named(Role::nx, "nx");
      cols[4] = named(Role::ny, "ny");
      cols[5] = named(Role::nz, "nz");
    }
    if (colour_at(6)) set_colours(6);
  } else if ((pts_ || pts_count_) && (m == 4 || m == 7) && from <= 3) {
    cols[3] = named(Role::field, "intensity");  // Leica PTS: x y z intensity [r g b]
    if (m == 7) set_colours(4);
  } else if (colour_at(3)) {
    set_colours(3);
  }
  return cols;
}

std::vector<Column> XyzReader::columns_for(const Row& first) {
  const std::size_t m = first.size;
  const bool want_normals = options_.xyz_normals.value_or(false);
  if (want_normals && m < 6)
    fail("normals were asked for (columns 4-6) but the first data line has " + std::to_string(m) + " columns");
  if (header_ && header_->comment && header_->names.size() != m) {
    // Prose that happens to start with x y z ("# X Y Z in metres"): a comment after all.
    warnings_.push_back(name_ + ": line " + std::to_string(header_->line) + ": the comment names " +
                        std::to_string(header_->names.size()) + " columns but the data has " + std::to_string(m) +
                        "; not taken as a header");
    header_.reset();
  }
  if (!header_) return default_columns(first, 0);

  const auto& names = header_->names;
  const std::string at_header = "the header (line " + std::to_string(header_->line) + ") names " +
                                std::to_string(names.size()) + " columns but the first data line has " +
                                std::to_string(m);
  if (names.size() < m) warnings_.push_back(name_ + ": " + at_header + "; the others are read without names");
  if (names.size() > m) warnings_.push_back(name_ + ": " + at_header + "; the extra names are ignored");
  std::vector<Column> cols = default_columns(first, names.size());
  bool header_normals = false;
  for (std::size_t c = 0; c < std::min(m, names.size()); ++c) {
    cols[c] = column_for_name(names[c]);
    if (cols[c].name.empty()) cols[c].name = default_field_name(c);
    header_normals |= cols[c].role == Role::nx || cols[c].role == Role::ny || cols[c].role == Role::nz;
  }
  if (options_.xyz_normals.has_value()) {
    for (auto& col : cols)  // the option overrides the header
      if (col.role == Role::nx || col.role == Role::ny || col.role == Role::nz) {
        if (!want_normals || !header_normals) col.role = Role::field;
      }
    if (want_normals && !header_normals) {
      cols[3].role = Role::nx;
      cols[4].role = Role::ny;
      cols[5].role = Role::nz;
    }
  }
  return cols;
}

void XyzReader::check_unique(const std::vector<Column>& columns) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const bool same = columns[i].role == Role::field ? columns[j].role == Role::field && columns[j].name == columns[i].name
                                                       : columns[j].role == columns[i].role;
      if (!same) continue;
      const std::size_t line = header_ ? header_->line : first_data_line_;
      throw Error(name_ + ": line " + std::to_string(line) + ": columns " + std::to_string(j + 1) + " and " +
                  std::to_string(i + 1) + " are both '" + columns[i].name + "'");
    }
  bool x = false, y = false, z = false;
  for (const auto& c : columns) {
    x |= c.role == Role::x;
    y |= c.role == Role::y;
    z |= c.role == Role::z;
  }
  if (!(x && y && z))
    throw Error(name_ + ": line " + std::to_string(first_data_line_) + ": no x, y and z columns among the " +
                std::to_string(columns.size()) + " columns of the first data line");
}

ReadResult XyzReader::read() {
  ReadResult result;
  result.report.format = CloudFormat::xyz;
  result.report.encoding = "ascii";
  // The total size, which only a seekable stream tells (0: unknown, no progress reports).
  const std::size_t total = remaining_bytes(in_).value_or(0);
  std::size_t next_progress = total > 0 && options_.progress ? kProgressStep : std::numeric_limits<std::size_t>::max();

  std::string_view line;
  if (!read_preamble(line)) return result;  // no data: read_cloud reports the empty file
  first_data_line_ = reader_.line_number();
  sep_ = separator_of(line, csv_);
  Row row;
  split_row(line, row);
  const std::size_t m = row.size;
  if (m > kMaxColumns) fail("more than " + std::to_string(kMaxColumns) + " columns");
  if (m < 3) fail("a point needs x, y and z but the line has " + std::to_string(m) + " column(s)");
  std::vector<Column> columns = columns_for(row);
  check_unique(columns);

  CloudBuilder builder(std::move(columns), name_, options_, Written::text);
  // Sized from the PTS count, else from the bytes left over the first line's length (lines of
  // one file are much alike), which spares the copies of a growing vector. See finish below.
  // A count that lies is capped by what the bytes left can hold (a record takes at least 6).
  const std::size_t left = total > reader_.offset() ? total - reader_.offset() : 0;
  if (pts_count_) builder.reserve(std::min(*pts_count_, total > 0 ? left / 6 + 1 : std::size_t(1) << 20));
  else if (left > 0) builder.reserve(left / (line.size() + 1) + 1);
  builder.add(row.values.data(), "line", first_data_line_);
  std::size_t records = 1, count_lines = pts_count_ ? 1 : 0;
  std::vector<double> values(m + 1);
  // The fast path: plain records parsed straight into a batch of consecutive lines (so that the
  // --strict message still names the right line), handed to the builder in one call.
  std::vector<double> batch(kBatch * m);
  std::size_t pending = 0, batch_line = 0;
  auto flush = [&] {
    if (pending > 0) builder.add_many(batch.data(), pending, "line", batch_line, 1);
    pending = 0;
  };
  while (reader_.next(line)) {
    if (reader_.offset() >= next_progress) {
      report(options_.progress, "read", std::min(1.0, double(reader_.offset()) / double(total)));
      next_progress += std::max(kProgressStep, total / 200);
    }
    if (parse_numbers(line, sep_, batch.data() + pending * m, m) == m) {
      if (pending == 0) batch_line = reader_.line_number();
      ++records;
      if (++pending == kBatch) flush();
      continue;
    }
    flush();
    std::string_view t = trim(line);
    if (t.empty() || is_comment(t)) continue;
    t = strip_trailing_separator(t, sep_);
    if (parse_numbers(t, sep_, values.data(), m) == m) {
      builder.add(values.data(), "line", reader_.line_number());
      ++records;
      continue;
    }
    std::size_t count = 0;
    if (pts_count_ && pts_count_line(t, count)) {  // concatenated PTS files: another section
      *pts_count_ += count;
      ++count_lines;
      continue;
    }
    split_row(t, row);  // throws for a token that is not a number
    fail(std::to_string(row.size) + (row.size > kMaxColumns ? "+" : "") + " columns, but the first data line (line " +
         std::to_string(first_data_line_) + ") has " + std::to_string(m));
  }
  flush();
  if (pts_count_ && *pts_count_ != records)
    result.report.warnings.push_back(name_ + ": the PTS count line" + (count_lines > 1 ? "s announce " : " announces ") +
                                     std::to_string(*pts_count_) + " points but the file holds " +
                                     std::to_string(records));
  for (auto& w : warnings_) result.report.warnings.push_back(std::move(w));
  result.cloud = builder.finish(result.report);
  release_spare_capacity(result.cloud);
  if (total > 0) report(options_.progress, "read", 1.0);
  return result;
}

// Header names for writing: one token each (no blanks or separators), never a number or a name
// the reader would take for a coordinate, normal or colour, never twice.
std::vector<std::string> field_names_for_writing(const Cloud& cloud, char separator) {
  std::vector<std::string> names;
  for (std::size_t f = 0; f < cloud.fields.size(); ++f) {
    std::string name = cloud.fields[f].name;
    for (char& c : name)
      if (std::isspace(static_cast<unsigned char>(c)) || c == separator || c == ',' || c == ';' || c == '"') c = '_';
    double ignored;
    if (name.empty()) name = "field" + std::to_string(f);
    if (parse_double(name, ignored) || column_for_name(name).role != Role::field) name = "field_" + name;
    std::string unique = name;
    for (int k = 2; std::find(names.begin(), names.end(), unique) != names.end(); ++k) unique = name + "_" + std::to_string(k);
    names.push_back(unique);
  }
  return names;
}

}  // namespace

ReadResult read_xyz(std::istream& in, const std::string& name, const ReadOptions& options) {
  return XyzReader(in, name, options).read();
}

void write_xyz(std::ostream& out, const Cloud& cloud, const WriteOptions& options, char separator) {
  if (options.precision < 1 || options.precision > 17)
    throw Error("write_cloud: precision=" + std::to_string(options.precision) + " is outside 1..17");
  const int precision = options.precision;
  const int world = world_precision(cloud.origin.cwiseAbs().maxCoeff(), precision);
  const std::vector<std::string> fields = field_names_for_writing(cloud, separator);

  std::string buffer = "x" + std::string(1, separator) + "y" + separator + "z";
  auto name = [&](const std::string& n) { buffer += separator; buffer += n; };
  if (cloud.has_normals()) { name("nx"); name("ny"); name("nz"); }
  if (cloud.has_colours()) { name("red"); name("green"); name("blue"); }
  for (const auto& f : fields) name(f);
  buffer += '\n';

  WorldCoordinates coordinates(cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    append_world(buffer, coordinates, i, world, separator);
    if (cloud.has_normals())
      for (int k = 0; k < 3; ++k) {
        buffer += separator;
        append_double(buffer, cloud.normals[i][k], precision);
      }
    if (cloud.has_colours()) {
      const Rgb8 c = cloud.colours[i];
      for (unsigned v : {unsigned(c.r), unsigned(c.g), unsigned(c.b)}) {
        buffer += separator;
        append_uint(buffer, v);
      }
    }
    for (const auto& f : cloud.fields) {
      buffer += separator;
      append_double(buffer, f.values[i], precision);
    }
    buffer += '\n';
    flush_if_full(out, buffer);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace cloudcurves::io_detail
