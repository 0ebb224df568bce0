#pragma once
// Internal: reads a stream in large blocks and hands out lines (without the end-of-line, "\r\n"
// and "\n" both accepted) with their 1-based numbers. Much faster than std::getline.
#include <cstddef>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves::io_detail {

class TextReader {
 public:
  explicit TextReader(std::istream& in, std::size_t block = 1 << 20);
  // Next line into `line`; false at end of input. The view stays valid until the next call.
  bool next(std::string_view& line);
  std::size_t line_number() const { return line_number_; }
  // Bytes consumed so far (for progress).
  std::size_t offset() const { return consumed_ + pos_; }

 private:
  bool refill();
  std::istream& in_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, pos_ = 0, end_ = 0, consumed_ = 0;
  std::size_t line_number_ = 0;
  bool eof_ = false;
  std::string long_line_;
};

// Splits `line` into tokens on spaces, tabs and (when `commas`) commas; empty tokens between
// consecutive commas count as tokens. Returns the number of tokens written (at most `max`).
std::size_t split_tokens(std::string_view line, bool commas, std::string_view* tokens, std::size_t max);

// Parses a whole token as a double (std::from_chars; also "nan", "inf"). False if not a number.
bool parse_double(std::string_view token, double& value);

}  // namespace cloudcurves::io_detail
