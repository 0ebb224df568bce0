#include "json_input.h"

#include <cloudcurves/core/error.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cloudcurves::cli {

namespace {
constexpr std::uintmax_t kMaxJsonBytes = 256u << 20;  // a request file larger than this is a mistake
}

JsonInput::JsonInput(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  if (std::filesystem::file_size(path, ec) > kMaxJsonBytes) throw Error(path + ": larger than 256 MB; not a request file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  try {
    root_ = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": byte " + std::to_string(e.byte) + ": invalid JSON");
  }
}

void JsonInput::fail(const std::string& where, const std::string& what) const {
  throw Error(path_ + ": " + (where.empty() ? "/" : where) + ": " + what);
}

const nlohmann::json& JsonInput::member(const nlohmann::json& j, const std::string& where, const std::string& key) const {
  if (!j.is_object()) fail(where, "expected an object");
  const auto it = j.find(key);
  if (it == j.end()) fail(where, "missing member \"" + key + "\"");
  return *it;
}

const nlohmann::json& JsonInput::array(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_array()) fail(where, "expected an array");
  return j;
}

double JsonInput::number(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_number()) fail(where, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(where, "not a finite number");
  return v;
}

Vec3d JsonInput::vec3(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z] of finite numbers");
  return {number(j[0], where + "/0"), number(j[1], where + "/1"), number(j[2], where + "/2")};
}

}  // namespace cloudcurves::cli
