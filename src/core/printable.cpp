#include <cloudcurves/core/printable.h>

namespace cloudcurves {

namespace {

// Length of the valid UTF-8 sequence starting at text[i] that encodes a printable code point, or
// 0. Overlong forms, surrogates and C1 controls count as not printable.
std::size_t printable_sequence(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  if (b >= 0x20 && b < 0x7f) return 1;
  std::size_t length = 0;
  unsigned code = 0;
  if (b >= 0xc2 && b <= 0xdf) length = 2, code = b & 0x1f;
  else if (b >= 0xe0 && b <= 0xef) length = 3, code = b & 0x0f;
  else if (b >= 0xf0 && b <= 0xf4) length = 4, code = b & 0x07;
  else return 0;
  if (i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3f);
  }
  const bool overlong = (length == 3 && code < 0x800) || (length == 4 && code < 0x10000);
  const bool surrogate = code >= 0xd800 && code <= 0xdfff;
  const bool c1 = code >= 0x80 && code <= 0x9f;
  if (overlong || surrogate || c1 || code > 0x10ffff) return 0;
  return length;
}

}  // namespace

std::string printable(std::string_view text) {
  static const char digits[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    if (const std::size_t n = printable_sequence(text, i)) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    const auto b = static_cast<unsigned char>(text[i++]);
    out += "\\x";
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

std::string quoted_text(std::string_view text, std::size_t max_bytes) {
  const bool cut = text.size() > max_bytes;
  return "'" + printable(text.substr(0, max_bytes)) + "'" + (cut ? "..." : "");
}

}  // namespace cloudcurves
