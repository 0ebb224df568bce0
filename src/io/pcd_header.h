#pragma once
// Internal: the PCD header (PCL's point cloud format, v0.5-0.7), parsed up to and including the
// DATA line. The reader (pcd_reader.cpp) decodes the points it describes.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace cloudcurves::io_detail {

enum class PcdData { ascii, binary, binary_compressed };

struct PcdField {
  std::string name;
  char type = 'F';          // 'I' signed, 'U' unsigned, 'F' floating point
  std::size_t size = 4;     // bytes per value: 1, 2, 4 or 8 (F: 4 or 8)
  std::size_t count = 1;    // values per point
  std::size_t offset = 0;   // byte offset of the first value in a binary record
  std::size_t bytes() const { return size * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  PcdData data = PcdData::ascii;
  std::size_t record_bytes = 0;  // one binary point: the sum of size * count
  std::size_t values = 0;        // one ascii point: the sum of count
  std::size_t fields_line = 0;   // the FIELDS line, for messages about the fields
  std::size_t lines = 0;         // header lines, DATA included
  std::size_t bytes = 0;         // header bytes, so the data starts at this offset
};

// Values per point beyond this are refused: no real descriptor comes near (SHOT has 361), and it
// bounds the work a hostile header can cause.
constexpr std::size_t kPcdMaxValues = 4096;

// Reads the header from `in`, leaving the stream at the first data byte. Throws Error naming
// `name` and the line for unknown keys, types or sizes, lists of different lengths, a POINTS
// that is not WIDTH * HEIGHT, a missing DATA line and other malformed lines.
PcdHeader read_pcd_header(std::istream& in, const std::string& name);

const char* pcd_data_name(PcdData data);

}  // namespace cloudcurves::io_detail
