#pragma once
// Reading JSON requests (the CLI's request files, the server's request bodies) with errors that
// name the source and the JSON path of the fault ("rays.json: /rays/3/n: expected [x, y, z] of
// finite numbers"). Shared by apps/cli and apps/server.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/error.h>

#include <array>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace cloudcurves::app {

// A fault in a JSON request: what() is "SOURCE: POINTER: DETAIL"; pointer() is the JSON pointer
// of the faulty value ("" for the whole document, e.g. a syntax error).
class JsonError : public Error {
 public:
  JsonError(const std::string& source, std::string pointer, std::string detail)
      : Error(source + ": " + (pointer.empty() ? "/" : pointer) + ": " + detail),
        pointer_(std::move(pointer)),
        detail_(std::move(detail)) {}
  const std::string& pointer() const { return pointer_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string pointer_, detail_;
};

// The values a number may take, for range checks whose message quotes the value sent and the range:
// "/slice_spacings: 1e-09 is outside [0.5, 100]".
struct Interval {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool open_min = false, open_max = false;  // true: the bound itself is outside
  bool contains(double v) const;
  std::string text() const;  // "[0.5, 100]", "(0, 1000]", ">= 0"
};

class JsonInput {
 public:
  // Reads and parses a file. Throws Error for a missing or oversized (> 256 MB) file, JsonError
  // (with the byte offset) for a syntax error.
  explicit JsonInput(const std::string& path);
  // Parses `text`; `source` names it in messages (e.g. "request"). Throws JsonError on syntax
  // errors (JSON has no NaN or Infinity literals, so those are syntax errors too).
  static JsonInput from_text(std::string_view text, std::string source);
  // Wraps an already parsed document.
  JsonInput(nlohmann::json root, std::string source) : path_(std::move(source)), root_(std::move(root)) {}

  const nlohmann::json& root() const { return root_; }
  const std::string& path() const { return path_; }

  // From now on members that no parser reads are refused (see allow_members): the server asks
  // this, so that a misspelt key ("sigmaa") is an error instead of a silent default.
  JsonInput& refuse_unknown_members() {
    strict_ = true;
    return *this;
  }
  // With refuse_unknown_members(): throws JsonError at `where`/KEY for the first member of the
  // object `j` not in `known`. Does nothing otherwise, or when `j` is not an object.
  void allow_members(const nlohmann::json& j, const std::string& where, std::initializer_list<std::string_view> known) const;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  // The member `key` of object `j` at JSON path `where`; Error when absent (or j not an object).
  const nlohmann::json& member(const nlohmann::json& j, const std::string& where, const std::string& key) const;
  const nlohmann::json& array(const nlohmann::json& j, const std::string& where) const;
  Vec3d vec3(const nlohmann::json& j, const std::string& where) const;
  // A finite number (a number too large for a double, e.g. 1e999, is refused as not finite).
  double number(const nlohmann::json& j, const std::string& where) const;
  // A finite number in `range`; the message quotes the number as sent.
  double number(const nlohmann::json& j, const std::string& where, const Interval& range) const;
  // An integer in [min, max]; the message quotes the integer as sent.
  long long integer(const nlohmann::json& j, const std::string& where, long long min, long long max) const;
  const std::string& string(const nlohmann::json& j, const std::string& where) const;
  bool boolean(const nlohmann::json& j, const std::string& where) const;
  template <std::size_t N>
  std::array<double, N> numbers(const nlohmann::json& j, const std::string& where) const {
    const auto& a = array(j, where);
    if (a.size() != N) fail(where, "expected " + std::to_string(N) + " numbers, got " + std::to_string(a.size()));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(a[i], where + "/" + std::to_string(i));
    return out;
  }

 private:
  JsonInput() = default;
  std::string path_;
  nlohmann::json root_;
  bool strict_ = false;
};

}  // namespace cloudcurves::app
