#include "json_input.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cloudcurves::app {

namespace {
constexpr std::uintmax_t kMaxJsonBytes = 256u << 20;  // a request file larger than this is a mistake

nlohmann::json parse(std::string_view text, const std::string& source) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    throw JsonError(source, "", "byte " + std::to_string(e.byte) + ": invalid JSON");
  } catch (const nlohmann::json::exception&) {  // out_of_range.406: a number overflows a double
    throw JsonError(source, "", "invalid JSON: a number is out of range");
  }
}
// A bound as people write it: 0.5, 100, 1e-06.
std::string bound_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A key as a JSON pointer token ("~" is written "~0", "/" "~1").
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}
}  // namespace

bool Interval::contains(double v) const {
  return (open_min ? v > min : v >= min) && (open_max ? v < max : v <= max);
}

std::string Interval::text() const {
  if (std::isinf(max)) return (open_min ? "> " : ">= ") + bound_text(min);
  if (std::isinf(min)) return (open_max ? "< " : "<= ") + bound_text(max);
  return (open_min ? "(" : "[") + bound_text(min) + ", " + bound_text(max) + (open_max ? ")" : "]");
}

JsonInput::JsonInput(const std::string& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a file");
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": not a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxJsonBytes) throw Error(path + ": larger than 256 MB; not a request file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  root_ = parse(text.str(), path);
}

JsonInput JsonInput::from_text(std::string_view text, std::string source) {
  JsonInput in;
  in.root_ = parse(text, source);
  in.path_ = std::move(source);
  return in;
}

void JsonInput::fail(const std::string& where, const std::string& what) const { throw JsonError(path_, where, what); }

void JsonInput::allow_members(const nlohmann::json& j, const std::string& where,
                              std::initializer_list<std::string_view> known) const {
  if (!strict_ || !j.is_object()) return;
  for (const auto& item : j.items()) {
    if (std::find(known.begin(), known.end(), item.key()) != known.end()) continue;
    std::string names;
    for (std::string_view k : known) names += (names.empty() ? "" : ", ") + std::string(k);
    // The key is quoted as JSON, so control characters in it reach no terminal raw.
    fail(where + "/" + pointer_token(item.key()),
         "unknown member " + nlohmann::json(item.key()).dump() + " (expected " + names + ")");
  }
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

double JsonInput::number(const nlohmann::json& j, const std::string& where, const Interval& range) const {
  const double v = number(j, where);
  if (!range.contains(v)) fail(where, j.dump() + " is outside " + range.text());
  return v;
}

long long JsonInput::integer(const nlohmann::json& j, const std::string& where, long long min, long long max) const {
  if (!j.is_number_integer()) fail(where, "expected an integer");
  // An unsigned value above max may not fit a long long: compare it as sent.
  const bool in_range = j.is_number_unsigned()
                            ? max >= 0 && j.get<unsigned long long>() <= static_cast<unsigned long long>(max) &&
                                  static_cast<long long>(j.get<unsigned long long>()) >= min
                            : j.get<long long>() >= min && j.get<long long>() <= max;
  if (!in_range) fail(where, j.dump() + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return j.get<long long>();
}

const std::string& JsonInput::string(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_string()) fail(where, "expected a string");
  return j.get_ref<const std::string&>();
}

bool JsonInput::boolean(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_boolean()) fail(where, "expected true or false");
  return j.get<bool>();
}

Vec3d JsonInput::vec3(const nlohmann::json& j, const std::string& where) const {
  if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z] of finite numbers");
  return {number(j[0], where + "/0"), number(j[1], where + "/1"), number(j[2], where + "/2")};
}

}  // namespace cloudcurves::app
