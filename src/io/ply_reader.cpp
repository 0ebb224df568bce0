// PLY reader: the header (ply.cpp) says where the vertex element is; its records go through
// CloudBuilder. Binary data is read in large blocks and decoded at precomputed offsets; elements
// before the vertex element are skipped, those after it are not read at all.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>

#include "cloud_builder.h"
#include "ply_header.h"
#include "readers.h"
#include "text_reader.h"

namespace cloudcurves::io_detail {

namespace {

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
constexpr std::size_t kBlockBytes = 1 << 20;      // binary read size; reused, so its pages fault once
constexpr std::size_t kProgressBytes = 8 << 20;   // report progress about this often

// Bytes left in the stream from its current position, when it can seek (files, strings).
std::optional<std::uint64_t> bytes_left(std::istream& in) {
  std::streambuf& sb = *in.rdbuf();
  const auto here = sb.pubseekoff(0, std::ios::cur, std::ios::in);
  if (here == std::streampos(-1)) return std::nullopt;
  const auto end = sb.pubseekoff(0, std::ios::end, std::ios::in);
  sb.pubseekpos(here, std::ios::in);
  if (end == std::streampos(-1) || end < here) return std::nullopt;
  return static_cast<std::uint64_t>(end - here);
}

std::uint64_t mul_saturated(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

std::uint64_t add_saturated(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

Column column_for(const PlyProperty& p) {
  Column c;
  c.name = p.name;
  const std::string& n = p.name;
  if (n == "x") c.role = Role::x;
  else if (n == "y") c.role = Role::y;
  else if (n == "z") c.role = Role::z;
  else if (n == "nx" || n == "normal_x") c.role = Role::nx;
  else if (n == "ny" || n == "normal_y") c.role = Role::ny;
  else if (n == "nz" || n == "normal_z") c.role = Role::nz;
  else if (n == "red" || n == "r" || n == "diffuse_red") c.role = Role::red;
  else if (n == "green" || n == "g" || n == "diffuse_green") c.role = Role::green;
  else if (n == "blue" || n == "b" || n == "diffuse_blue") c.role = Role::blue;
  else c.role = Role::field;
  if (c.role == Role::red || c.role == Role::green || c.role == Role::blue) {
    // 8-bit colours as they are; float colours are in [0, 1]; 16-bit colours span 0..65535.
    if (ply_type_is_float(p.type)) c.colour_scale = 255.0;
    else if (p.type == PlyType::uint16) c.colour_scale = 255.0 / 65535.0;
  }
  return c;
}

// Reads the stream in large blocks; records may straddle blocks, so ensure() moves the unread
// tail to the front before reading more.
class ByteBlocks {
 public:
  ByteBlocks(std::istream& in, std::uint64_t start, std::size_t block)
      : in_(in), buffer_(new unsigned char[block]), capacity_(block), base_(start) {}

  // At least `n` contiguous bytes at data(); false if the input ends first.
  bool ensure(std::size_t n) {
    if (end_ - pos_ >= n) return true;
    const std::size_t tail = end_ - pos_;
    if (pos_ > 0 && tail > 0) std::memmove(buffer_.get(), buffer_.get() + pos_, tail);
    base_ += pos_;
    pos_ = 0;
    end_ = tail;
    if (capacity_ < n) {
      std::unique_ptr<unsigned char[]> bigger(new unsigned char[n]);
      std::memcpy(bigger.get(), buffer_.get(), end_);
      buffer_ = std::move(bigger);
      capacity_ = n;
    }
    while (end_ < n) {
      in_.read(reinterpret_cast<char*>(buffer_.get()) + end_, static_cast<std::streamsize>(capacity_ - end_));
      const auto got = static_cast<std::size_t>(in_.gcount());
      if (got == 0) return false;
      end_ += got;
    }
    return true;
  }
  const unsigned char* data() const { return buffer_.get() + pos_; }
  std::size_t available() const { return end_ - pos_; }
  void advance(std::size_t n) { pos_ += n; }
  // Discards `n` bytes; false if the input ends first.
  bool skip(std::uint64_t n) {
    while (n > 0) {
      if (pos_ == end_ && !ensure(1)) return false;
      const std::size_t step = static_cast<std::size_t>(std::min<std::uint64_t>(n, end_ - pos_));
      pos_ += step;
      n -= step;
    }
    return true;
  }
  // Offset in the stream of data()[0], for messages.
  std::uint64_t offset() const { return base_ + pos_; }

 private:
  std::istream& in_;
  std::unique_ptr<unsigned char[]> buffer_;  // not value-initialised: read() fills it
  std::size_t capacity_, pos_ = 0, end_ = 0;
  std::uint64_t base_;
};

template <bool Swap, typename U>
U load_raw(const unsigned char* p) {
  U v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (Swap) {
    if constexpr (sizeof(U) == 2) v = __builtin_bswap16(v);
    else if constexpr (sizeof(U) == 4) v = __builtin_bswap32(v);
    else if constexpr (sizeof(U) == 8) v = __builtin_bswap64(v);
  }
  return v;
}

template <bool Swap>
double load(PlyType t, const unsigned char* p) {
  switch (t) {
    case PlyType::int8: return static_cast<std::int8_t>(p[0]);
    case PlyType::uint8: return p[0];
    case PlyType::int16: return static_cast<std::int16_t>(load_raw<Swap, std::uint16_t>(p));
    case PlyType::uint16: return load_raw<Swap, std::uint16_t>(p);
    case PlyType::int32: return static_cast<std::int32_t>(load_raw<Swap, std::uint32_t>(p));
    case PlyType::uint32: return load_raw<Swap, std::uint32_t>(p);
    case PlyType::float32: {
      const std::uint32_t bits = load_raw<Swap, std::uint32_t>(p);
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    case PlyType::float64: {
      const std::uint64_t bits = load_raw<Swap, std::uint64_t>(p);
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
  }
  return 0;
}

// One column of `n` fixed-size records into every `out_stride`-th double.
template <bool Swap, typename T>
void decode_column(const unsigned char* p, std::size_t record, std::size_t n, double* out, std::size_t out_stride) {
  using Raw = std::conditional_t<sizeof(T) == 1, std::uint8_t,
              std::conditional_t<sizeof(T) == 2, std::uint16_t,
              std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  for (std::size_t i = 0; i < n; ++i, p += record, out += out_stride) {
    const Raw raw = load_raw<Swap, Raw>(p);
    T value;
    std::memcpy(&value, &raw, sizeof value);
    *out = static_cast<double>(value);
  }
}

template <bool Swap>
void decode_column(PlyType t, const unsigned char* p, std::size_t record, std::size_t n, double* out,
                   std::size_t out_stride) {
  switch (t) {
    case PlyType::int8: return decode_column<Swap, std::int8_t>(p, record, n, out, out_stride);
    case PlyType::uint8: return decode_column<Swap, std::uint8_t>(p, record, n, out, out_stride);
    case PlyType::int16: return decode_column<Swap, std::int16_t>(p, record, n, out, out_stride);
    case PlyType::uint16: return decode_column<Swap, std::uint16_t>(p, record, n, out, out_stride);
    case PlyType::int32: return decode_column<Swap, std::int32_t>(p, record, n, out, out_stride);
    case PlyType::uint32: return decode_column<Swap, std::uint32_t>(p, record, n, out, out_stride);
    case PlyType::float32: return decode_column<Swap, float>(p, record, n, out, out_stride);
    case PlyType::float64: return decode_column<Swap, double>(p, record, n, out, out_stride);
  }
}

struct Slot {
  std::size_t offset;  // within a fixed-size record
  PlyType type;
};

class PlyBodyReader {
 public:
  PlyBodyReader(std::istream& in, const std::string& name, const PlyHeader& header, std::size_t vertex,
                CloudBuilder& builder, const ReadOptions& options, std::optional<std::uint64_t> left)
      : in_(in), name_(name), header_(header), vertex_(vertex), builder_(builder), options_(options), left_(left) {}

  void read() {
    if (header_.encoding == PlyEncoding::ascii) {
      read_ascii();
    } else {
      const bool swap = (header_.encoding == PlyEncoding::binary_little_endian) != kHostLittleEndian;
      if (swap) read_binary<true>();
      else read_binary<false>();
    }
    report(options_.progress, "read", 1.0);
  }

 private:
  const PlyElement& vertex() const { return header_.elements[vertex_]; }

  [[noreturn]] void binary_truncated(const PlyElement& e, std::uint64_t record, std::uint64_t at) const {
    throw Error(name_ + ": byte " + std::to_string(at) + ": data ends inside record " + std::to_string(record + 1) +
                " of the " + std::to_string(e.count) + " '" + e.name + "' records the header declares (truncated file)");
  }

  // A hostile count must fail here, before anything is allocated or looped over.
  void check_sizes() const {
    if (!left_) return;
    std::uint64_t need = 0;
    for (std::size_t i = 0; i <= vertex_; ++i) {
      const PlyElement& e = header_.elements[i];
      need = add_saturated(need, mul_saturated(e.count, e.min_record_bytes()));
      if (need > *left_)
        throw Error(name_ + ": byte " + std::to_string(header_.bytes) + ": the header declares " +
                    std::to_string(e.count) + " '" + e.name + "' records (at least " +
                    std::to_string(e.min_record_bytes()) + " bytes each), more than the " + std::to_string(*left_) +
                    " bytes after the header can hold (truncated file or wrong count)");
    }
  }

  template <bool Swap>
  std::int64_t load_count(PlyType t, const unsigned char* p) const {
    switch (t) {
      case PlyType::int8: return static_cast<std::int8_t>(p[0]);
      case PlyType::uint8: return p[0];
      case PlyType::int16: return static_cast<std::int16_t>(load_raw<Swap, std::uint16_t>(p));
      case PlyType::uint16: return load_raw<Swap, std::uint16_t>(p);
      case PlyType::int32: return static_cast<std::int32_t>(load_raw<Swap, std::uint32_t>(p));
      case PlyType::uint32: return load_raw<Swap, std::uint32_t>(p);
      default: return 0;  // the header refuses float counts
    }
  }

  // One record with lists, walked property by property. `values` gets the scalars (vertex only).
  template <bool Swap>
  void walk_record(ByteBlocks& blocks, const PlyElement& e, std::uint64_t record, double* values) {
    std::size_t column = 0;
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) {
        const std::size_t cs = ply_type_size(p.count_type);
        if (!blocks.ensure(cs)) binary_truncated(e, record, blocks.offset() + blocks.available());
        const std::int64_t count = load_count<Swap>(p.count_type, blocks.data());
        if (count < 0)
          throw Error(name_ + ": byte " + std::to_string(blocks.offset()) + ": negative list length " +
                      std::to_string(count) + " for property '" + p.name + "' of '" + e.name + "' record " +
                      std::to_string(record + 1));
        blocks.advance(cs);
        if (!blocks.skip(static_cast<std::uint64_t>(count) * ply_type_size(p.type)))
          binary_truncated(e, record, blocks.offset());
      } else {
        const std::size_t s = ply_type_size(p.type);
        if (!blocks.ensure(s)) binary_truncated(e, record, blocks.offset() + blocks.available());
        if (values) values[column++] = load<Swap>(p.type, blocks.data());
        blocks.advance(s);
      }
    }
  }

  template <bool Swap>
  void read_binary() {
    check_sizes();
    std::size_t block = kBlockBytes;
    if (left_) block = static_cast<std::size_t>(std::clamp<std::uint64_t>(*left_, 4096, kBlockBytes));
    ByteBlocks blocks(in_, header_.bytes, block);

    for (std::size_t i = 0; i < vertex_; ++i) {
      const PlyElement& e = header_.elements[i];
      if (!e.has_lists()) {
        const std::uint64_t start = blocks.offset(), rec = e.min_record_bytes();
        if (!blocks.skip(mul_saturated(e.count, rec))) {
          const std::uint64_t at = blocks.offset();
          binary_truncated(e, (at - start) / rec, at);  // rec > 0: an empty record cannot run out
        }
      } else {
        for (std::uint64_t r = 0; r < e.count; ++r) walk_record<Swap>(blocks, e, r, nullptr);
      }
    }

    const PlyElement& v = vertex();
    std::vector<double> values(builder_.columns());
    report(options_.progress, "read", 0.0);
    if (v.has_lists()) {
      std::uint64_t next_report = kProgressBytes;
      for (std::uint64_t r = 0; r < v.count; ++r) {
        const std::uint64_t at = blocks.offset();
        walk_record<Swap>(blocks, v, r, values.data());
        builder_.add(values.data(), "byte", at);
        if (at >= next_report) {
          report(options_.progress, "read", static_cast<double>(r) / v.count);
          next_report = at + kProgressBytes;
        }
      }
      return;
    }

    std::vector<Slot> slots;
    std::size_t offset = 0;
    for (const PlyProperty& p : v.properties) {
      slots.push_back({offset, p.type});
      offset += ply_type_size(p.type);
    }
    const std::size_t record = offset;
    const std::size_t columns = slots.size();
    // Decoded a batch at a time, so the builder's per-point checks are hoisted out of the loop.
    constexpr std::size_t kBatch = 4096;
    values.resize(kBatch * columns);
    std::uint64_t next_report = blocks.offset() + kProgressBytes;
    for (std::uint64_t done = 0; done < v.count;) {
      if (!blocks.ensure(record)) binary_truncated(v, done, blocks.offset() + blocks.available());
      const std::size_t n = static_cast<std::size_t>(
          std::min<std::uint64_t>({blocks.available() / record, v.count - done, kBatch}));
      // Column by column: one type switch per column and batch, not per value.
      for (std::size_t c = 0; c < columns; ++c)
        decode_column<Swap>(slots[c].type, blocks.data() + slots[c].offset, record, n, values.data() + c, columns);
      builder_.add_many(values.data(), n, "byte", blocks.offset(), record);
      blocks.advance(n * record);
      done += n;
      if (blocks.offset() >= next_report) {
        report(options_.progress, "read", static_cast<double>(done) / v.count);
        next_report = blocks.offset() + kProgressBytes;
      }
    }
  }

  [[noreturn]] void ascii_fail(std::size_t line, const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(line) + ": " + what);
  }

  static bool next_token(std::string_view line, std::size_t& pos, std::string_view& token) {
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; };
    while (pos < line.size() && blank(line[pos])) ++pos;
    if (pos == line.size()) return false;
    const std::size_t b = pos;
    while (pos < line.size() && !blank(line[pos])) ++pos;
    token = line.substr(b, pos - b);
    return true;
  }

  // Next line holding a token; false at end of input.
  static bool next_record_line(TextReader& text, std::string_view& line) {
    while (text.next(line)) {
      std::size_t pos = 0;
      std::string_view t;
      if (next_token(line, pos, t)) return true;
    }
    return false;
  }

  void read_ascii() {
    TextReader text(in_, name_, header_.lines);
    const std::size_t first_line = header_.lines;
    auto line_no = [&] { return first_line + text.line_number(); };
    std::string_view line;
    for (std::size_t i = 0; i < vertex_; ++i) {
      const PlyElement& e = header_.elements[i];
      if (e.properties.empty()) continue;  // records without properties take no line
      for (std::uint64_t r = 0; r < e.count; ++r)
        if (!next_record_line(text, line))
          ascii_fail(line_no() + 1, "file ends inside '" + e.name + "' record " + std::to_string(r + 1) + " of " +
                                        std::to_string(e.count));
    }

    const PlyElement& v = vertex();
    std::vector<double> values(builder_.columns());
    std::uint64_t next_report = kProgressBytes;
    report(options_.progress, "read", 0.0);
    bool warned_extra = false;
    for (std::uint64_t r = 0; r < v.count; ++r) {
      if (!next_record_line(text, line))
        ascii_fail(line_no() + 1, "file ends after " + std::to_string(r) + " of the " + std::to_string(v.count) +
                                      " vertices the header declares (truncated file)");
      std::size_t pos = 0, column = 0, found = 0;
      std::string_view token;
      for (const PlyProperty& p : v.properties) {
        if (!next_token(line, pos, token))
          ascii_fail(line_no(), "too few values: found " + std::to_string(found) + ", property '" + p.name +
                                    "' is missing");
        ++found;
        double value;
        if (!parse_double(token, value))
          ascii_fail(line_no(), quoted_text(token, 40) + " is not a number (property '" + p.name + "')");
        if (!p.is_list) {
          values[column++] = value;
          continue;
        }
        if (!(value >= 0 && value < 1e18) || value != std::floor(value))
          ascii_fail(line_no(), "list length " + quoted_text(token, 40) + " of property '" + p.name +
                                    "' is not a non-negative integer");
        for (auto k = static_cast<std::uint64_t>(value); k > 0; --k) {
          if (!next_token(line, pos, token))
            ascii_fail(line_no(), "too few values: list '" + p.name + "' is shorter than its length " +
                                      std::to_string(static_cast<std::uint64_t>(value)));
          ++found;
        }
      }
      if (!warned_extra && next_token(line, pos, token)) {
        warned_extra = true;
        warnings_.push_back(name_ + ": line " + std::to_string(line_no()) +
                            ": values beyond the declared vertex properties are ignored (first such line)");
      }
      builder_.add(values.data(), "line", line_no());
      if (text.offset() >= next_report) {
        report(options_.progress, "read", static_cast<double>(r) / v.count);
        next_report = text.offset() + kProgressBytes;
      }
    }
  }

 public:
  std::vector<std::string> warnings_;

 private:
  std::istream& in_;
  const std::string& name_;
  const PlyHeader& header_;
  std::size_t vertex_;
  CloudBuilder& builder_;
  const ReadOptions& options_;
  std::optional<std::uint64_t> left_;
};

}  // namespace

ReadResult read_ply(std::istream& in, const std::string& name, const ReadOptions& options) {
  const PlyHeader header = read_ply_header(in, name);
  ReadResult result;
  result.report.encoding = ply_encoding_name(header.encoding);

  std::size_t vertex = header.elements.size();
  for (std::size_t i = 0; i < header.elements.size(); ++i) {
    if (header.elements[i].name == "vertex") vertex = i;
    if (header.elements[i].name == "face") result.report.faces = static_cast<std::size_t>(header.elements[i].count);
  }
  if (vertex == header.elements.size()) throw Error(name + ": line " + std::to_string(header.lines) + ": the header has no 'vertex' element");
  const PlyElement& v = header.elements[vertex];

  std::vector<Column> columns;
  int role_line[static_cast<int>(Role::ignore) + 1] = {};
  for (const PlyProperty& p : v.properties) {
    if (p.is_list) continue;  // lists in the vertex element (rare) carry nothing we keep
    columns.push_back(column_for(p));
    const Role role = columns.back().role;
    if (role == Role::field) continue;
    int& seen = role_line[static_cast<int>(role)];
    if (seen != 0)
      throw Error(name + ": line " + std::to_string(p.line) + ": property '" + p.name +
                  "' means the same as the one on line " + std::to_string(seen));
    seen = static_cast<int>(p.line);
  }
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const PlyProperty& p : v.properties) found = found || (!p.is_list && p.name == axis);
    if (!found)
      throw Error(name + ": line " + std::to_string(v.line) + ": element 'vertex' has no scalar property '" + axis + "'");
  }

  const std::optional<std::uint64_t> left = bytes_left(in);
  bool float32 = true;
  for (const PlyProperty& p : v.properties)
    if (!p.is_list && (p.name == "x" || p.name == "y" || p.name == "z")) float32 = float32 && p.type == PlyType::float32;
  const Written written = header.encoding == PlyEncoding::ascii ? Written::text
                          : float32                             ? Written::float32
                                                                : Written::binary;
  CloudBuilder builder(std::move(columns), name, options, written);
  std::uint64_t expect = v.count;
  if (header.encoding == PlyEncoding::ascii) {
    // Each value takes a character and a separator at least.
    if (left) expect = std::min<std::uint64_t>(expect, *left / (2 * v.properties.size()) + 1);
  } else if (left) {
    expect = std::min<std::uint64_t>(expect, *left / std::max<std::size_t>(1, v.min_record_bytes()));
  } else {
    expect = std::min<std::uint64_t>(expect, 1u << 20);
  }
  builder.reserve(static_cast<std::size_t>(expect));

  PlyBodyReader body(in, name, header, vertex, builder, options, left);
  body.read();
  result.cloud = builder.finish(result.report);
  for (auto& w : body.warnings_) result.report.warnings.push_back(std::move(w));
  return result;
}

}  // namespace cloudcurves::io_detail
