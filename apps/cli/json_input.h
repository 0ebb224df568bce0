#pragma once
// Reading the JSON request files of `project` and `draw` with errors that name the file and the
// JSON path of the fault ("rays.json: /rays/3/n: expected [x, y, z] of finite numbers").
#include <cloudcurves/core/cloud.h>

#include <array>
#include <nlohmann/json.hpp>
#include <string>

namespace cloudcurves::cli {

class JsonInput {
 public:
  explicit JsonInput(const std::string& path);  // throws Error: missing file, syntax (byte offset)
  const nlohmann::json& root() const { return root_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  // The member `key` of object `j` at JSON path `where`; Error when absent (or j not an object).
  const nlohmann::json& member(const nlohmann::json& j, const std::string& where, const std::string& key) const;
  const nlohmann::json& array(const nlohmann::json& j, const std::string& where) const;
  Vec3d vec3(const nlohmann::json& j, const std::string& where) const;
  double number(const nlohmann::json& j, const std::string& where) const;
  template <std::size_t N>
  std::array<double, N> numbers(const nlohmann::json& j, const std::string& where) const {
    const auto& a = array(j, where);
    if (a.size() != N) fail(where, "expected " + std::to_string(N) + " numbers, got " + std::to_string(a.size()));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(a[i], where + "/" + std::to_string(i));
    return out;
  }

 private:
  std::string path_;
  nlohmann::json root_;
};

}  // namespace cloudcurves::cli
