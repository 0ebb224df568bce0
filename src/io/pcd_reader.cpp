// PCD reader: ascii, binary (point-major records) and binary_compressed (LZF, field-major).
// Every value goes through CloudBuilder, so organized clouds lose their NaN points there.
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/printable.h>

#include <lzf.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

#include "cloud_builder.h"
#include "pcd_header.h"
#include "readers.h"
#include "text_reader.h"

namespace cloudcurves::io_detail {

namespace {

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
constexpr std::size_t kBatchBytes = 1 << 20;
// LZF's longest back reference turns 3 bytes into 264, so no stream expands more than 88 times.
constexpr std::uint64_t kLzfMaxRatio = 88;

std::optional<std::uint64_t> bytes_left(std::istream& in) {
  std::streambuf& sb = *in.rdbuf();
  const auto here = sb.pubseekoff(0, std::ios::cur, std::ios::in);
  if (here == std::streampos(-1)) return std::nullopt;
  const auto end = sb.pubseekoff(0, std::ios::end, std::ios::in);
  sb.pubseekpos(here, std::ios::in);
  if (end == std::streampos(-1) || end < here) return std::nullopt;
  return static_cast<std::uint64_t>(end - here);
}

// PCD is little endian, as PCL writes it on every platform it runs on.
template <typename T>
T load_le(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (!kHostLittleEndian && sizeof(T) > 1) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof v);
  }
  return v;
}

// One value of each of `n` points, `stride` bytes apart, into every `out_stride`-th double.
template <typename T>
void decode(const unsigned char* p, std::size_t stride, std::size_t n, double* out, std::size_t out_stride) {
  for (std::size_t i = 0; i < n; ++i, p += stride, out += out_stride) *out = static_cast<double>(load_le<T>(p));
}

void decode(char type, std::size_t size, const unsigned char* p, std::size_t stride, std::size_t n, double* out,
            std::size_t out_stride) {
  switch (type == 'F' ? size * 10 : type == 'I' ? size : size + 100) {
    case 1: return decode<std::int8_t>(p, stride, n, out, out_stride);
    case 2: return decode<std::int16_t>(p, stride, n, out, out_stride);
    case 4: return decode<std::int32_t>(p, stride, n, out, out_stride);
    case 8: return decode<std::int64_t>(p, stride, n, out, out_stride);
    case 101: return decode<std::uint8_t>(p, stride, n, out, out_stride);
    case 102: return decode<std::uint16_t>(p, stride, n, out, out_stride);
    case 104: return decode<std::uint32_t>(p, stride, n, out, out_stride);
    case 108: return decode<std::uint64_t>(p, stride, n, out, out_stride);
    case 40: return decode<float>(p, stride, n, out, out_stride);
    case 80: return decode<double>(p, stride, n, out, out_stride);
    default: return;  // the header refuses other sizes
  }
}

// PCL packs colours into 32 bits, 0x00RRGGBB (rgb, stored as a float) or 0xAARRGGBB (rgba).
void unpack_rgb(std::uint32_t bits, double* out) {
  out[0] = (bits >> 16) & 0xff;
  out[1] = (bits >> 8) & 0xff;
  out[2] = bits & 0xff;
}

// Where one value of the file goes.
struct Source {
  std::size_t field = 0;     // index into the header's fields
  std::size_t element = 0;   // 0..count-1 within the field
  std::size_t token = 0;     // position on an ascii line
  bool packed_rgb = false;   // expands into three columns
  bool skip = false;         // padding ("_")
  std::size_t column = 0;    // first builder column
};

class PcdReader {
 public:
  PcdReader(std::istream& in, const std::string& name, const ReadOptions& options)
      : in_(in), name_(name), options_(options) {}

  ReadResult read() {
    h_ = read_pcd_header(in_, name_);
    left_ = bytes_left(in_);
    plan();
    ReadResult result;
    result.report.encoding = pcd_data_name(h_.data);
    bool float32 = true;
    for (const PcdField& f : h_.fields)
      if (f.name == "x" || f.name == "y" || f.name == "z") float32 = float32 && f.type == 'F' && f.size == 4;
    const Written written = h_.data == PcdData::ascii ? Written::text : float32 ? Written::float32 : Written::binary;
    CloudBuilder builder(columns_, name_, options_, written);
    builder_ = &builder;
    std::uint64_t expect = h_.points;
    if (left_) {
      const std::uint64_t per_point = h_.data == PcdData::ascii ? 2 * h_.values : h_.record_bytes;
      // binary_compressed can hold 88 times its size; the others hold no more than their bytes.
      const std::uint64_t room = h_.data == PcdData::binary_compressed ? *left_ * kLzfMaxRatio : *left_;
      expect = std::min<std::uint64_t>(expect, room / per_point + 1);
    } else {
      expect = std::min<std::uint64_t>(expect, 1u << 20);
    }
    builder.reserve(static_cast<std::size_t>(expect));
    report(options_.progress, "read", 0.0);
    switch (h_.data) {
      case PcdData::ascii: read_ascii(); break;
      case PcdData::binary: read_binary(); break;
      case PcdData::binary_compressed: read_compressed(); break;
    }
    report(options_.progress, "read", 1.0);
    result.cloud = builder.finish(result.report);
    for (auto& w : warnings_) result.report.warnings.push_back(std::move(w));
    return result;
  }

 private:
  [[noreturn]] void fail_at(const char* kind, std::uint64_t where, const std::string& what) const {
    throw Error(name_ + ": " + kind + " " + std::to_string(where) + ": " + what);
  }

  void plan() {
    int role_seen[static_cast<int>(Role::ignore) + 1] = {};
    std::size_t token = 0;
    for (std::size_t f = 0; f < h_.fields.size(); ++f) {
      const PcdField& field = h_.fields[f];
      const std::string& n = field.name;
      for (std::size_t e = 0; e < field.count; ++e, ++token) {
        Source s;
        s.field = f;
        s.element = e;
        s.token = token;
        s.column = columns_.size();
        Column c;
        c.role = Role::field;
        c.name = field.count == 1 ? n : n + "_" + std::to_string(e);
        if (field.count == 1) {
          if (n == "x") c.role = Role::x;
          else if (n == "y") c.role = Role::y;
          else if (n == "z") c.role = Role::z;
          else if (n == "normal_x" || n == "nx") c.role = Role::nx;
          else if (n == "normal_y" || n == "ny") c.role = Role::ny;
          else if (n == "normal_z" || n == "nz") c.role = Role::nz;
          else if ((n == "rgb" || n == "rgba") && field.size == 4) s.packed_rgb = true;
        }
        if (n == "_") {
          s.skip = true;
        } else if (s.packed_rgb) {
          if (role_seen[static_cast<int>(Role::red)])
            fail_at("line", h_.fields_line, "fields 'rgb' and 'rgba' both give the colour");
          role_seen[static_cast<int>(Role::red)] = 1;
          for (Role r : {Role::red, Role::green, Role::blue}) columns_.push_back({r, n, 1.0});
        } else {
          if (c.role != Role::field) {
            int& seen = role_seen[static_cast<int>(c.role)];
            if (seen) fail_at("line", h_.fields_line, "field '" + n + "' gives the same value as an earlier one");
            seen = 1;
          }
          columns_.push_back(std::move(c));
        }
        sources_.push_back(s);
      }
    }
    for (Role r : {Role::x, Role::y, Role::z})
      if (!role_seen[static_cast<int>(r)])
        fail_at("line", h_.fields_line, std::string("no field '") + (r == Role::x ? "x" : r == Role::y ? "y" : "z") + "'");
  }

  // Decodes `n` points into batch_, value (f, e) of point i at `base(f) + i * stride(f) + e * size`.
  template <typename Base, typename Stride>
  void decode_batch(const unsigned char* data, std::size_t n, Base base, Stride stride) {
    const std::size_t cols = columns_.size();
    batch_.resize(n * cols);
    for (const Source& s : sources_) {
      if (s.skip) continue;
      const PcdField& f = h_.fields[s.field];
      const unsigned char* p = data + base(f) + s.element * f.size;
      const std::size_t step = stride(f);
      if (s.packed_rgb) {
        for (std::size_t i = 0; i < n; ++i, p += step) unpack_rgb(load_le<std::uint32_t>(p), &batch_[i * cols + s.column]);
      } else {
        decode(f.type, f.size, p, step, n, batch_.data() + s.column, cols);
      }
    }
  }

  void progress(std::uint64_t done) const {
    if (h_.points > 0) report(options_.progress, "read", static_cast<double>(done) / h_.points);
  }

  void check_binary_size() const {
    if (!left_) return;
    const std::uint64_t need = h_.record_bytes != 0 && h_.points > std::numeric_limits<std::uint64_t>::max() / h_.record_bytes
                                   ? std::numeric_limits<std::uint64_t>::max()
                                   : h_.points * h_.record_bytes;
    if (need > *left_)
      fail_at("byte", h_.bytes,
              "the header declares " + std::to_string(h_.points) + " points of " + std::to_string(h_.record_bytes) +
                  " bytes, more than the " + std::to_string(*left_) + " bytes after the header (truncated file or wrong POINTS)");
  }

  void read_binary() {
    check_binary_size();
    const std::size_t record = h_.record_bytes;
    const std::size_t per_batch = std::max<std::size_t>(1, kBatchBytes / record);
    std::vector<unsigned char> buffer(std::min<std::uint64_t>(per_batch, std::max<std::uint64_t>(h_.points, 1)) * record);
    for (std::uint64_t done = 0; done < h_.points;) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(per_batch, h_.points - done));
      in_.read(reinterpret_cast<char*>(buffer.data()), static_cast<std::streamsize>(n * record));
      const auto got = static_cast<std::size_t>(in_.gcount());
      const std::uint64_t at = h_.bytes + done * record;
      if (got < n * record)
        fail_at("byte", at + got, "data ends inside point " + std::to_string(done + got / record + 1) + " of the " +
                                      std::to_string(h_.points) + " the header declares (truncated file)");
      decode_batch(buffer.data(), n, [](const PcdField& f) { return f.offset; }, [record](const PcdField&) { return record; });
      builder_->add_many(batch_.data(), n, "byte", static_cast<std::size_t>(at), record);
      done += n;
      progress(done);
    }
  }

  void read_compressed() {
    unsigned char sizes[8];
    in_.read(reinterpret_cast<char*>(sizes), 8);
    if (in_.gcount() != 8)
      fail_at("byte", h_.bytes + static_cast<std::uint64_t>(in_.gcount()),
              "file ends inside the binary_compressed sizes");
    const std::uint32_t compressed = load_le<std::uint32_t>(sizes), raw = load_le<std::uint32_t>(sizes + 4);
    const std::uint64_t expected = h_.points > std::numeric_limits<std::uint32_t>::max() ? std::numeric_limits<std::uint64_t>::max()
                                                                                         : h_.points * h_.record_bytes;
    if (raw != expected)
      fail_at("byte", h_.bytes + 4, "uncompressed size " + std::to_string(raw) + " is not POINTS * point size = " +
                                        std::to_string(h_.points) + " * " + std::to_string(h_.record_bytes));
    if (left_ && compressed > *left_ - 8)
      fail_at("byte", h_.bytes, "compressed size " + std::to_string(compressed) + " reaches beyond the end of the file (" +
                                    std::to_string(*left_ - 8) + " bytes follow)");
    if (raw == 0) return;
    if (raw > kLzfMaxRatio * compressed + 16)
      fail_at("byte", h_.bytes, "compressed size " + std::to_string(compressed) + " cannot hold " + std::to_string(raw) +
                                    " bytes of LZF data");
    // Read in steps, so a size that lies on a pipe fails at the end of the data, not in malloc.
    std::vector<unsigned char> packed;
    while (packed.size() < compressed) {
      const std::size_t old = packed.size();
      const std::size_t step = std::min<std::size_t>(compressed - old, std::max<std::size_t>(old, 1 << 20));
      packed.resize(old + step);
      in_.read(reinterpret_cast<char*>(packed.data() + old), static_cast<std::streamsize>(step));
      const auto got = static_cast<std::size_t>(in_.gcount());
      if (got < step)
        fail_at("byte", h_.bytes + 8 + old + got, "file ends inside the compressed data (" + std::to_string(compressed) +
                                                      " bytes declared)");
    }
    std::vector<unsigned char> data(raw);
    const unsigned int out = lzf_decompress(packed.data(), compressed, data.data(), raw);
    if (out != raw)
      fail_at("byte", h_.bytes + 8, "LZF decompression failed (" + std::string(out == 0 ? "corrupt data" : "short data") +
                                        "): got " + std::to_string(out) + " of " + std::to_string(raw) + " bytes");
    // Field-major: all values of the first field, then all of the second...
    const std::uint64_t points = h_.points;
    const std::size_t per_batch = std::max<std::size_t>(1, kBatchBytes / std::max<std::size_t>(1, h_.record_bytes));
    for (std::uint64_t done = 0; done < points;) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(per_batch, points - done));
      decode_batch(
          data.data(), n, [&](const PcdField& f) { return points * f.offset + done * f.bytes(); },
          [](const PcdField& f) { return f.bytes(); });
      builder_->add_many(batch_.data(), n, "point", static_cast<std::size_t>(done + 1), 1);
      done += n;
      progress(done);
    }
  }

  void read_ascii() {
    TextReader text(in_, name_, h_.lines);
    std::vector<std::string_view> tokens(h_.values + 1);
    std::vector<double> row(columns_.size());
    std::string_view line;
    bool warned_extra = false;
    const std::size_t first = h_.lines;
    std::size_t next_report = kBatchBytes * 4;
    for (std::uint64_t done = 0; done < h_.points; ++done) {
      std::size_t n = 0;
      while (n == 0) {
        if (!text.next(line))
          fail_at("line", first + text.line_number() + 1,
                  "file ends after " + std::to_string(done) + " of the " + std::to_string(h_.points) +
                      " points the header declares (truncated file)");
        n = split_tokens(line, false, tokens.data(), tokens.size());
      }
      const std::size_t line_no = first + text.line_number();
      if (n < h_.values)
        fail_at("line", line_no, "too few values: " + std::to_string(n) + " of the " + std::to_string(h_.values) +
                                     " the fields need");
      if (n > h_.values && !warned_extra) {
        warned_extra = true;
        warnings_.push_back(name_ + ": line " + std::to_string(line_no) +
                            ": values beyond the declared fields are ignored (first such line)");
      }
      for (const Source& s : sources_) {
        if (s.skip) continue;
        const std::string_view t = tokens[s.token];
        double v;
        if (!parse_double(t, v))
          fail_at("line", line_no, quoted_text(t, 40) + " is not a number (field '" +
                                       h_.fields[s.field].name + "')");
        if (s.packed_rgb) {
          // PCL writes the packed bits as an integer; older files print the float itself.
          std::uint32_t bits = 0;
          if (v >= 0 && v <= 4294967295.0 && t.find_first_not_of("0123456789+") == std::string_view::npos) {
            bits = static_cast<std::uint32_t>(v);
          } else {
            const float f = static_cast<float>(v);
            std::memcpy(&bits, &f, 4);
          }
          unpack_rgb(bits, &row[s.column]);
        } else {
          row[s.column] = v;
        }
      }
      builder_->add(row.data(), "line", line_no);
      if (text.offset() >= next_report) {
        progress(done);
        next_report = text.offset() + kBatchBytes * 4;
      }
    }
  }

  std::istream& in_;
  const std::string& name_;
  const ReadOptions& options_;
  PcdHeader h_;
  std::optional<std::uint64_t> left_;
  std::vector<Column> columns_;
  std::vector<Source> sources_;
  std::vector<double> batch_;
  std::vector<std::string> warnings_;
  CloudBuilder* builder_ = nullptr;
};

}  // namespace

ReadResult read_pcd(std::istream& in, const std::string& name, const ReadOptions& options) {
  return PcdReader(in, name, options).read();
}

}  // namespace cloudcurves::io_detail
