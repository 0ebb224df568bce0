#pragma once
// Internal: the text formats' shared machinery. Reading: a stream read in large blocks and handed
// out as lines (without the end-of-line, "\r\n" and "\n" both accepted) with their 1-based
// numbers, much faster than std::getline; tokenizing; from_chars number parsing. Writing: number
// formatting with to_chars into a buffer, so writers never go through iostream formatting.
#include <cstddef>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves::io_detail {

// The longest line a text reader accepts: a line of 512 numbers takes about 12 KiB, so anything
// this long is not a point file (a binary blob, /dev/zero), and reading it must not grow a buffer
// without bound.
constexpr std::size_t kMaxTextLine = std::size_t{1} << 20;

class TextReader {
 public:
  // `name` and `lines_before` (lines of a header read by someone else) are for the message of a
  // line over kMaxTextLine only; line_number() counts from this reader's first line.
  TextReader(std::istream& in, std::string name, std::size_t lines_before = 0);
  // Next line into `line`; false at end of input. The view stays valid until the next call.
  // A UTF-8 byte order mark before the first line is dropped (Windows editors write one). A
  // stream whose first block has carriage returns and no '\n' has classic Mac line ends ("\r").
  // Throws Error naming the file and line for a line longer than kMaxTextLine bytes.
  bool next(std::string_view& line);
  std::size_t line_number() const { return line_number_; }
  // Bytes consumed so far (for progress).
  std::size_t offset() const { return consumed_ + pos_; }

 private:
  bool refill();
  std::istream& in_;
  std::string name_;
  std::size_t lines_before_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0, end_ = 0, consumed_ = 0;
  std::size_t line_number_ = 0;
  bool eof_ = false;
  bool first_fill_ = true;
  char end_of_line_ = '\n';
};

// The size of a seekable stream's remaining input, or nothing (pipes); the position is kept.
std::optional<std::size_t> remaining_bytes(std::istream& in);

// Splits `line` into tokens on spaces, tabs and (when `commas`) commas; empty tokens between
// consecutive commas count as tokens. Returns the number of tokens written (at most `max`).
std::size_t split_tokens(std::string_view line, bool commas, std::string_view* tokens, std::size_t max);
// The same with any separator: '\0' splits on runs of blanks, another character (',' ';') splits
// on that character with blanks around each token trimmed.
std::size_t split_tokens(std::string_view line, char separator, std::string_view* tokens, std::size_t max);

// Parses a whole token as a double (std::from_chars; also "nan", "inf", a leading '+'). Values
// beyond double range become +-inf or 0, as strtod gives them. False if not a number.
bool parse_double(std::string_view token, double& value);

// Parses a line of numbers split as split_tokens(line, separator, ...) splits it, in one pass:
// the fast path of the text readers. Returns the number of values (at most max + 1: more than
// `max` tokens stops there), or kNotNumbers when a token is not a number or is empty; then the
// caller re-splits the line to name the token.
constexpr std::size_t kNotNumbers = static_cast<std::size_t>(-1);
std::size_t parse_numbers(std::string_view line, char separator, double* values, std::size_t max);

// True for a token of decimal digits only (an optional leading '+'), as colour columns are.
bool is_unsigned_integer(std::string_view token);

// Skips blanks (space, tab, CR, FF, VT) at the front and back.
std::string_view trim(std::string_view s);

// Writing: appends `value` with `precision` significant digits (%.Ng style), or, with precision 0,
// the shortest text that reads back as the same double.
void append_double(std::string& buffer, double value, int precision);
void append_uint(std::string& buffer, unsigned long long value);
// Significant digits needed to print world coordinates origin + point: `precision` digits for the
// local float value plus one per decimal digit of the origin's integer part, at most 17.
int world_precision(double origin_magnitude, int precision);
// Writes `buffer` to `out` and clears it once it holds more than `threshold` bytes.
inline void flush_if_full(std::ostream& out, std::string& buffer, std::size_t threshold = 1 << 16) {
  if (buffer.size() < threshold) return;
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  buffer.clear();
}

}  // namespace cloudcurves::io_detail
