#include "text_reader.h"

#include <charconv>
#include <cstring>

namespace cloudcurves::io_detail {

TextReader::TextReader(std::istream& in, std::size_t block) : in_(in), buffer_(block) {}

bool TextReader::refill() {
  // Move the unread tail to the front, then fill the rest.
  const std::size_t tail = end_ - pos_;
  if (pos_ > 0 && tail > 0) std::memmove(buffer_.data(), buffer_.data() + pos_, tail);
  consumed_ += pos_;
  pos_ = 0;
  end_ = tail;
  if (end_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);  // one very long line
  in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  const auto got = static_cast<std::size_t>(in_.gcount());
  end_ += got;
  if (got == 0) eof_ = true;
  return got > 0;
}

bool TextReader::next(std::string_view& line) {
  for (;;) {
    const char* start = buffer_.data() + pos_;
    const void* nl = std::memchr(start, '\n', end_ - pos_);
    if (nl != nullptr) {
      const char* stop = static_cast<const char*>(nl);
      std::size_t len = static_cast<std::size_t>(stop - start);
      pos_ += len + 1;
      if (len > 0 && start[len - 1] == '\r') --len;
      line = std::string_view(start, len);
      ++line_number_;
      return true;
    }
    if (eof_ || !refill()) {
      if (pos_ == end_) return false;
      // Last line without a newline.
      std::size_t len = end_ - pos_;
      const char* s = buffer_.data() + pos_;
      pos_ = end_;
      if (len > 0 && s[len - 1] == '\r') --len;
      line = std::string_view(s, len);
      ++line_number_;
      return true;
    }
  }
}

std::size_t split_tokens(std::string_view line, bool commas, std::string_view* tokens, std::size_t max) {
  std::size_t n = 0, i = 0;
  const std::size_t size = line.size();
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; };
  if (!commas) {
    while (i < size && n < max) {
      while (i < size && is_space(line[i])) ++i;
      if (i == size) break;
      const std::size_t b = i;
      while (i < size && !is_space(line[i])) ++i;
      tokens[n++] = line.substr(b, i - b);
    }
    return n;
  }
  // Comma separated (spaces around fields are trimmed; a line of spaces only has no token).
  std::size_t b = 0;
  bool any = false;
  for (std::size_t k = 0; k < size; ++k)
    if (!is_space(line[k])) { any = true; break; }
  if (!any) return 0;
  while (n < max) {
    std::size_t e = line.find(',', b);
    if (e == std::string_view::npos) e = size;
    std::size_t tb = b, te = e;
    while (tb < te && is_space(line[tb])) ++tb;
    while (te > tb && is_space(line[te - 1])) --te;
    tokens[n++] = line.substr(tb, te - tb);
    if (e == size) break;
    b = e + 1;
  }
  return n;
}

bool parse_double(std::string_view token, double& value) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  if (*first == '+') ++first;  // from_chars rejects a leading '+'
  if (first == last) return false;
  const auto result = std::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

}  // namespace cloudcurves::io_detail
