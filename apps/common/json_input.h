#pragma once
// Reading JSON requests (the CLI's request files, the server's request bodies) with errors that
// name the source and the JSON path of the fault ("rays.json: /rays/3/n: expected [x, y, z] of
// finite numbers"). Shared by apps/cli and apps/server.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/error.h>

#include <array>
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

  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  // The member `key` of object `j` at JSON path `where`; Error when absent (or j not an object).
  const nlohmann::json& member(const nlohmann::json& j, const std::string& where, const std::string& key) const;
  const nlohmann::json& array(const nlohmann::json& j, const std::string& where) const;
  Vec3d vec3(const nlohmann::json& j, const std::string& where) const;
  // A finite number (a number too large for a double, e.g. 1e999, is refused as not finite).
  double number(const nlohmann::json& j, const std::string& where) const;
  // An integer in [min, max].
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
};

}  // namespace cloudcurves::app
