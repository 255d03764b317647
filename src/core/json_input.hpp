#pragma once
// Reading JSON files given to baresa. Every failure is an InputError naming the file (exit
// code 2): malformed text, nesting deeper than json_input::max_depth, and any field of the
// wrong type or a required field that is missing. The typed accessors say which field; reading
// code also runs inside json_input::guarded, so a nlohmann::json exception that escapes a
// check (a get<> on a value of another type, an at() on a missing key) is still an InputError.
#include <baresa/core/error.hpp>
#include <cmath>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace baresa::json_input {

using nlohmann::json;

// Nesting limit (arrays and objects within one another, at most this many levels, a scalar
// inside the innermost counting as one more): baresa's own files are a few levels deep; printing and copying a value
// recurse per level, so a hostile "[[[[..." of 10^5 levels would exhaust the stack.
inline constexpr int max_depth = 64;

// The nlohmann message without its "[json.exception.type_error.302] " prefix, on one line.
inline std::string reason(const std::exception& e) {
  std::string s = e.what();
  if (s.rfind("[json.exception.", 0) == 0) {
    const auto close = s.find("] ");
    if (close != std::string::npos) s = s.substr(close + 2);
  }
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

namespace detail {
struct TooDeep {};
inline json parse_with_depth_limit(std::istream& in, const std::string& file) {
  try {
    return json::parse(in, [](int depth, json::parse_event_t, json&) {
      if (depth >= max_depth) throw TooDeep{};
      return true;
    });
  } catch (const TooDeep&) {
    throw InputError(file + ": JSON nested deeper than " + std::to_string(max_depth) + " levels");
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw InputError(file + ": malformed JSON (" + reason(e) + ")");
  }
}
}  // namespace detail

// Parses a whole stream or text; malformed JSON is "FILE: malformed JSON (...)".
inline json parse(std::istream& in, const std::string& file) {
  return detail::parse_with_depth_limit(in, file);
}
inline json parse_text(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  return detail::parse_with_depth_limit(in, file);
}

// Runs read(); a nlohmann::json exception escaping it becomes "FILE: wrong JSON (...)".
template <class F>
auto guarded(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const json::exception& e) {
    throw InputError(file + ": unexpected JSON content (" + reason(e) + ")");
  }
}

// ---- typed fields: `where` names the object for messages ("model.json", "stage 2") ----

[[noreturn]] inline void fail(const std::string& file, const std::string& what) {
  throw InputError(file + ": " + what);
}

inline const char* type_name(const json& v) { return v.type_name(); }

inline void require_object(const json& j, const std::string& file, const std::string& what) {
  if (!j.is_object()) fail(file, what + " must be a JSON object, not " + type_name(j));
}

inline std::optional<std::string> optional_string(const json& obj, const char* key,
                                                  const std::string& file) {
  if (!obj.contains(key)) return std::nullopt;
  const json& v = obj.at(key);
  if (!v.is_string()) fail(file, "\"" + std::string(key) + "\" must be a string, not " + type_name(v));
  return v.get<std::string>();
}
inline std::string string_field(const json& obj, const char* key, const std::string& file) {
  auto s = optional_string(obj, key, file);
  if (!s) fail(file, "missing \"" + std::string(key) + "\"");
  return *s;
}
inline std::string string_or(const json& obj, const char* key, const std::string& fallback,
                             const std::string& file) {
  return optional_string(obj, key, file).value_or(fallback);
}

inline std::optional<double> optional_number(const json& obj, const char* key, const std::string& file) {
  if (!obj.contains(key)) return std::nullopt;
  const json& v = obj.at(key);
  if (!v.is_number()) fail(file, "\"" + std::string(key) + "\" must be a number, not " + type_name(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(file, "\"" + std::string(key) + "\" is not finite");
  return d;
}
inline double number_or(const json& obj, const char* key, double fallback, const std::string& file) {
  return optional_number(obj, key, file).value_or(fallback);
}

inline std::optional<long long> optional_integer(const json& obj, const char* key,
                                                 const std::string& file) {
  if (!obj.contains(key)) return std::nullopt;
  const json& v = obj.at(key);
  if (!v.is_number_integer())
    fail(file, "\"" + std::string(key) + "\" must be an integer, not " + type_name(v));
  if (v.is_number_unsigned() && v.get<unsigned long long>() > 1ULL << 62)
    fail(file, "\"" + std::string(key) + "\" is out of range");
  return v.get<long long>();
}
inline long long integer_field(const json& obj, const char* key, const std::string& file) {
  auto v = optional_integer(obj, key, file);
  if (!v) fail(file, "missing \"" + std::string(key) + "\"");
  return *v;
}

// An array (absent: nullptr when !required).
inline const json* optional_array(const json& obj, const char* key, const std::string& file) {
  if (!obj.contains(key)) return nullptr;
  const json& v = obj.at(key);
  if (!v.is_array()) fail(file, "\"" + std::string(key) + "\" must be an array, not " + type_name(v));
  return &v;
}
inline const json& array_field(const json& obj, const char* key, const std::string& file) {
  const json* a = optional_array(obj, key, file);
  if (!a) fail(file, "missing \"" + std::string(key) + "\"");
  return *a;
}

inline std::vector<std::string> strings(const json& arr, const std::string& file, const std::string& what) {
  if (!arr.is_array()) fail(file, what + " must be an array of strings, not " + type_name(arr));
  std::vector<std::string> out;
  for (const auto& s : arr) {
    if (!s.is_string()) fail(file, what + " holds a " + std::string(type_name(s)) + ", not a string");
    out.push_back(s.get<std::string>());
  }
  return out;
}

}  // namespace baresa::json_input
