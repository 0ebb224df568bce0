#include "text_reader.h"

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace cloudcurves::io_detail {

namespace {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

// from_chars refuses values beyond double range; strtod gives +-inf (overflow) or +-0
// (underflow) for them. Decides which from the decimal exponent of the leading digit.
double out_of_range_value(const char* first, const char* last) {
  const bool negative = first != last && *first == '-';
  const char* p = first + (negative ? 1 : 0);
  long magnitude = 0;
  bool seen_digit = false;
  for (; p != last && is_digit(*p); ++p) {
    if (*p != '0' || seen_digit) {
      seen_digit = true;
      if (magnitude < 100000) ++magnitude;
    }
  }
  if (p != last && *p == '.') {
    for (++p; p != last && is_digit(*p); ++p) {
      if (seen_digit) continue;
      if (*p != '0') seen_digit = true;
      else if (magnitude > -100000) --magnitude;
    }
  }
  if (p != last && (*p == 'e' || *p == 'E')) {
    ++p;
    const bool negative_exponent = p != last && *p == '-';
    if (p != last && (*p == '-' || *p == '+')) ++p;
    long exponent = 0;
    for (; p != last && is_digit(*p); ++p)
      if (exponent < 100000) exponent = exponent * 10 + (*p - '0');
    magnitude += negative_exponent ? -exponent : exponent;
  }
  const double value = magnitude > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return negative ? -value : value;
}

// Parses one number starting at `p`; returns where it ends, or nullptr if none starts there.
inline const char* parse_number(const char* p, const char* last, double& value) {
  if (p != last && *p == '+') {  // from_chars refuses a leading '+'
    ++p;
    if (p == last || *p == '-' || *p == '+') return nullptr;
  }
  const auto result = std::from_chars(p, last, value);
  if (result.ec == std::errc()) return result.ptr;
  if (result.ec == std::errc::result_out_of_range && result.ptr != p) {
    value = out_of_range_value(p, result.ptr);
    return result.ptr;
  }
  return nullptr;
}

}  // namespace

// A small input gets a small buffer: readers run on many tiny streams (tests, fuzzing).
TextReader::TextReader(std::istream& in, std::string name, std::size_t lines_before)
    : in_(in), name_(std::move(name)), lines_before_(lines_before) {
  std::size_t block = std::size_t{1} << 20;
  if (const auto left = remaining_bytes(in)) block = std::min(block, *left + 1);
  buffer_.resize(std::max<std::size_t>(block, 64));
}

bool TextReader::refill() {
  // Move the unread tail to the front, then fill the rest.
  const std::size_t tail = end_ - pos_;
  if (pos_ > 0 && tail > 0) std::memmove(buffer_.data(), buffer_.data() + pos_, tail);
  consumed_ += pos_;
  pos_ = 0;
  end_ = tail;
  if (end_ == buffer_.size()) {  // one very long line
    if (end_ >= kMaxTextLine)
      throw Error(name_ + ": line " + std::to_string(lines_before_ + line_number_ + 1) + ": longer than " +
                  std::to_string(kMaxTextLine) + " bytes without a line end (not a text point file)");
    buffer_.resize(buffer_.size() * 2);
  }
  in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  const auto got = static_cast<std::size_t>(in_.gcount());
  end_ += got;
  if (got == 0) eof_ = true;
  if (first_fill_ && got > 0) {
    first_fill_ = false;
    if (!std::memchr(buffer_.data(), '\n', end_) && std::memchr(buffer_.data(), '\r', end_)) end_of_line_ = '\r';
  }
  return got > 0;
}

bool TextReader::next(std::string_view& line) {
  for (;;) {
    const char* start = buffer_.data() + pos_;
    const void* nl = pos_ < end_ ? std::memchr(start, end_of_line_, end_ - pos_) : nullptr;
    std::size_t len = 0;
    if (nl != nullptr) {
      len = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      pos_ += len + 1;
    } else if (eof_ || !refill()) {
      if (pos_ == end_) return false;
      start = buffer_.data() + pos_;  // refill() may have moved the data
      len = end_ - pos_;              // last line without a newline
      pos_ = end_;
    } else {
      continue;
    }
    if (len > 0 && start[len - 1] == '\r') --len;
    line = std::string_view(start, len);
    if (++line_number_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    return true;
  }
}

std::optional<std::size_t> remaining_bytes(std::istream& in) {
  if (!in) return std::nullopt;
  const std::streampos here = in.tellg();
  if (here == std::streampos(-1)) {
    in.clear();
    return std::nullopt;
  }
  in.seekg(0, std::ios::end);
  const std::streampos end = in.tellg();
  in.clear();
  in.seekg(here);
  if (end == std::streampos(-1) || !in || end < here) {
    in.clear();
    return std::nullopt;
  }
  return static_cast<std::size_t>(end - here);
}

std::size_t split_tokens(std::string_view line, bool commas, std::string_view* tokens, std::size_t max) {
  return split_tokens(line, commas ? ',' : '\0', tokens, max);
}

std::size_t split_tokens(std::string_view line, char separator, std::string_view* tokens, std::size_t max) {
  std::size_t n = 0, i = 0;
  const std::size_t size = line.size();
  if (separator == '\0') {
    while (i < size && n < max) {
      while (i < size && is_blank(line[i])) ++i;
      if (i == size) break;
      const std::size_t b = i;
      while (i < size && !is_blank(line[i])) ++i;
      tokens[n++] = line.substr(b, i - b);
    }
    return n;
  }
  // Separated fields, blanks around each trimmed; a line of blanks only has no token.
  if (trim(line).empty()) return 0;
  std::size_t b = 0;
  while (n < max) {
    std::size_t e = line.find(separator, b);
    if (e == std::string_view::npos) e = size;
    tokens[n++] = trim(line.substr(b, e - b));
    if (e == size) break;
    b = e + 1;
  }
  return n;
}

bool parse_double(std::string_view token, double& value) {
  const char* last = token.data() + token.size();
  return !token.empty() && parse_number(token.data(), last, value) == last;
}

std::size_t parse_numbers(std::string_view line, char separator, double* values, std::size_t max) {
  const char* p = line.data();
  const char* const end = p + line.size();
  std::size_t n = 0;
  if (separator == '\0') {
    for (;;) {
      while (p != end && is_blank(*p)) ++p;
      if (p == end) return n;
      if (n == max) return max + 1;
      const char* q = parse_number(p, end, values[n]);
      if (q == nullptr || (q != end && !is_blank(*q))) return kNotNumbers;
      ++n;
      p = q;
    }
  }
  while (p != end && is_blank(*p)) ++p;
  if (p == end) return 0;
  for (;;) {
    if (n == max) return max + 1;
    while (p != end && is_blank(*p)) ++p;
    const char* q = parse_number(p, end, values[n]);
    if (q == nullptr) return kNotNumbers;
    while (q != end && is_blank(*q)) ++q;
    ++n;
    if (q == end) return n;
    if (*q != separator) return kNotNumbers;
    p = q + 1;
  }
}

bool is_unsigned_integer(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  return !token.empty() && std::all_of(token.begin(), token.end(), is_digit);
}

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_blank(s[b])) ++b;
  while (e > b && is_blank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

void append_double(std::string& buffer, double value, int precision) {
  char text[64];
  const auto result = precision > 0 ? std::to_chars(text, text + sizeof text, value, std::chars_format::general, precision)
                                    : std::to_chars(text, text + sizeof text, value);
  buffer.append(text, result.ptr);
}

void append_uint(std::string& buffer, unsigned long long value) {
  char text[24];
  const auto result = std::to_chars(text, text + sizeof text, value);
  buffer.append(text, result.ptr);
}

int world_precision(double origin_magnitude, int precision) {
  int digits = 0;
  if (std::isfinite(origin_magnitude) && origin_magnitude >= 1)
    digits = static_cast<int>(std::floor(std::log10(origin_magnitude))) + 1;
  return std::clamp(precision + digits, 1, 17);
}

}  // namespace cloudcurves::io_detail
