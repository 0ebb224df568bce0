#pragma once
// Internal: the PLY header (elements, their properties and the encoding), parsed from the stream
// up to and including the "end_header" line. Shared by the reader's ascii and binary paths.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace cloudcurves::io_detail {

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };
enum class PlyEncoding { ascii, binary_little_endian, binary_big_endian };

inline std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::int8: case PlyType::uint8: return 1;
    case PlyType::int16: case PlyType::uint16: return 2;
    case PlyType::int32: case PlyType::uint32: case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 0;
}

inline bool ply_type_is_float(PlyType t) { return t == PlyType::float32 || t == PlyType::float64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;    // the value type (the item type for a list)
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  // lists only; always an integer type
  std::size_t line = 0;                 // header line that declared it, for messages
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t line = 0;

  bool has_lists() const;
  // Bytes of one binary record without lists; with lists, the bytes of one with empty lists.
  std::size_t min_record_bytes() const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<PlyElement> elements;
  std::size_t lines = 0;  // lines in the header, "end_header" included
  std::size_t bytes = 0;  // bytes in the header, so the data starts at this offset
};

// Properties per element beyond this are refused: no real file comes near, and it bounds the
// work a hostile header can cause.
constexpr std::size_t kPlyMaxProperties = 4096;

// Reads the header from `in`, leaving the stream at the first data byte. Throws Error naming
// `name` and the header line for a missing magic, unknown format or type, a property declared
// twice, a missing end_header and other malformed lines.
PlyHeader read_ply_header(std::istream& in, const std::string& name);

const char* ply_encoding_name(PlyEncoding encoding);

}  // namespace cloudcurves::io_detail
