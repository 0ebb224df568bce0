#pragma once
// Internal: pieces shared by the binary/ascii writers (PLY, PCD).
#include <cloudcurves/core/cloud.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <set>
#include <string>
#include <vector>

namespace cloudcurves::io_detail {

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

// Appends v in little-endian byte order.
template <typename T>
void put(std::vector<char>& buf, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  if constexpr (!kHostLittleEndian) std::reverse(bytes, bytes + sizeof(T));
  buf.insert(buf.end(), bytes, bytes + sizeof(T));
}

// Appends v as shortest text with `precision` significant digits; precision 0: the shortest text
// that reads back as the same value.
template <typename T>
void put_text(std::string& s, T v, int precision) {
  char tmp[64];
  const auto r = precision > 0 ? std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general, precision)
                               : std::to_chars(tmp, tmp + sizeof tmp, v);
  s.append(tmp, r.ptr);
}

// Field names as file property names: no blanks, unique, and never one in `reserved` that the
// reader would take for a coordinate, normal or colour (such a field gets the "scalar_" prefix
// CloudCompare uses).
inline std::vector<std::string> safe_field_names(const Cloud& cloud, const std::set<std::string>& reserved) {
  std::set<std::string> used;
  std::vector<std::string> names;
  for (const auto& f : cloud.fields) {
    std::string n = f.name;
    for (char& c : n)
      if (static_cast<unsigned char>(c) <= ' ' || c == 127) c = '_';
    while (reserved.count(n) || used.count(n)) n = "scalar_" + n;
    used.insert(n);
    names.push_back(n);
  }
  return names;
}

}  // namespace cloudcurves::io_detail
