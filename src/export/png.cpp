// A minimal PNG writer for greyscale rasters embedded in SVGs: the chunk framing is written
// here, the deflate stream and the CRCs come from zlib.
#include "export/illustration_internal.h"

#include <cloudcurves/core/error.h>

#include <cstdlib>
#include <zlib.h>

namespace cloudcurves::illustration_detail {

namespace {

void put_u32(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>(v >> 24));
  out.push_back(static_cast<char>(v >> 16));
  out.push_back(static_cast<char>(v >> 8));
  out.push_back(static_cast<char>(v));
}

void chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + start), static_cast<uInt>(out.size() - start));
  put_u32(out, static_cast<std::uint32_t>(crc));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

}  // namespace

std::string encode_png_grey(const std::vector<std::uint8_t>& pixels, int width, int height) {
  if (width <= 0 || height <= 0 || pixels.size() != static_cast<std::size_t>(width) * height)
    throw Error("encode_png_grey: " + std::to_string(pixels.size()) + " pixels for " + std::to_string(width) + " x " +
                std::to_string(height));
  // Each row with the filter whose output has the smallest sum of |signed bytes| (the usual
  // heuristic; one byte per pixel).
  std::string raw;
  raw.reserve(static_cast<std::size_t>(width + 1) * height);
  std::vector<std::uint8_t> candidate(static_cast<std::size_t>(width)), best(static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = pixels.data() + static_cast<std::size_t>(y) * width;
    const std::uint8_t* up = y > 0 ? row - width : nullptr;
    long best_cost = -1;
    int best_filter = 0;
    for (int filter = 0; filter < 5; ++filter) {
      long cost = 0;
      for (int x = 0; x < width; ++x) {
        const int a = x > 0 ? row[x - 1] : 0, b = up ? up[x] : 0, c = (x > 0 && up) ? up[x - 1] : 0;
        int predicted = 0;
        if (filter == 1) predicted = a;
        if (filter == 2) predicted = b;
        if (filter == 3) predicted = (a + b) / 2;
        if (filter == 4) predicted = paeth(a, b, c);
        const auto v = static_cast<std::uint8_t>(row[x] - predicted);
        candidate[x] = v;
        cost += v < 128 ? v : 256 - v;
      }
      if (best_cost < 0 || cost < best_cost) {
        best_cost = cost;
        best_filter = filter;
        best.swap(candidate);
      }
    }
    raw.push_back(static_cast<char>(best_filter));
    raw.append(reinterpret_cast<const char*>(best.data()), best.size());
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(&packed[0]), &packed_size, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw Error("encode_png_grey: zlib compress2 failed");
  packed.resize(packed_size);
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  put_u32(header, static_cast<std::uint32_t>(width));
  put_u32(header, static_cast<std::uint32_t>(height));
  header += std::string("\x08\x00\x00\x00\x00", 5);  // 8 bits, greyscale, deflate, adaptive filters, no interlace
  chunk(out, "IHDR", header);
  chunk(out, "IDAT", packed);
  chunk(out, "IEND", "");
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const std::uint32_t v = (static_cast<std::uint8_t>(bytes[k]) << 16) | (static_cast<std::uint8_t>(bytes[k + 1]) << 8) |
                            static_cast<std::uint8_t>(bytes[k + 2]);
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (k < bytes.size()) {
    std::uint32_t v = static_cast<std::uint8_t>(bytes[k]) << 16;
    if (k + 1 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[k + 1]) << 8;
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += k + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace cloudcurves::illustration_detail
