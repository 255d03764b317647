#include <baresa/core/error.hpp>
#include <baresa/match/schedule.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "match/schedule_defaults.hpp"

namespace baresa {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw InputError(source + ": " + what);
}

// A key that was renamed: its old spelling fails with the new one instead of being ignored.
const std::map<std::string, std::string>& renamed_stage_keys() {
  static const std::map<std::string, std::string> renamed = {{"steps", "points"}, {"method", "sum_method"}};
  return renamed;
}

void check_keys(const json& obj, const std::set<std::string>& allowed, const std::string& source,
                const std::string& where) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (allowed.count(it.key())) continue;
    const auto renamed = renamed_stage_keys().find(it.key());
    if (renamed != renamed_stage_keys().end())
      fail(source, where + ": \"" + it.key() + "\" is now \"" + renamed->second + "\"");
    fail(source, "unknown key \"" + it.key() + "\" in " + where);
  }
}

double number(const json& obj, const char* key, double fallback, const std::string& source,
              const std::string& where) {
  if (!obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_number()) fail(source, std::string(where) + ": \"" + key + "\" must be a number");
  return v.get<double>();
}

// obj[key] read by `parse` (a name to an enum value), `fallback` when obj has no such key; a
// value that is no string, or a name parse refuses, fails naming the accepted names.
template <class Value, class Parse>
Value named_value(const json& obj, const char* key, Value fallback, Parse parse, const char* accepted,
                  const std::string& source, const std::string& where) {
  if (!obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_string()) fail(source, where + ": \"" + key + "\" must be a string");
  try {
    return parse(v.get<std::string>());
  } catch (const InputError&) {
    fail(source, where + ": \"" + key + "\" must be " + accepted);
  }
}

// The schedule object `doc` (parsed JSON); `source` names it in error messages.
Schedule schedule_from_json(const json& doc, const std::string& source) {
  if (!doc.is_object()) fail(source, "a schedule must be a JSON object");
  check_keys(doc, {"name", "description", "sigma_unit", "stages"}, source, "the schedule");
  Schedule s;
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) fail(source, "\"name\" must be a string");
    s.name = doc["name"].get<std::string>();
  }
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) fail(source, "\"description\" must be a string");
    s.description = doc["description"].get<std::string>();
  }
  if (doc.contains("sigma_unit")) {
    const std::string u = doc["sigma_unit"].is_string() ? doc["sigma_unit"].get<std::string>() : "";
    if (u == "metres" || u == "meters")
      s.sigma_unit = SigmaUnit::Metres;
    else if (u == "diagonal")
      s.sigma_unit = SigmaUnit::Diagonal;
    else
      fail(source, "\"sigma_unit\" must be \"metres\" or \"diagonal\"");
  }
  if (!doc.contains("stages") || !doc["stages"].is_array() || doc["stages"].empty())
    fail(source, "\"stages\" must be a non-empty array");
  int prev_points = 2;
  int index = 0;
  for (const json& st : doc["stages"]) {
    const std::string where = "stage " + std::to_string(index);
    if (!st.is_object()) fail(source, where + " must be an object");
    check_keys(st, {"sigma", "lambda", "kernel", "sum_method", "iterations", "points", "tolerance"}, source, where);
    if (!st.contains("sigma") || !st.contains("lambda"))
      fail(source, where + " needs \"sigma\" and \"lambda\"");
    ScheduleStage stage;
    stage.sigma = number(st, "sigma", 0, source, where);
    stage.lambda = number(st, "lambda", 0, source, where);
    stage.tolerance = number(st, "tolerance", stage.tolerance, source, where);
    const double it = number(st, "iterations", stage.iterations, source, where);
    const double points = number(st, "points", prev_points, source, where);
    if (!(stage.sigma > 0) || !std::isfinite(stage.sigma))
      fail(source, where + ": \"sigma\" must be positive");
    if (!(stage.lambda >= 0) || !std::isfinite(stage.lambda))
      fail(source, where + ": \"lambda\" must be >= 0");
    if (!(stage.tolerance >= 0)) fail(source, where + ": \"tolerance\" must be >= 0");
    if (it < 0 || it != std::floor(it) || it > 1e7)
      fail(source, where + ": \"iterations\" must be a non-negative integer");
    if (points < 2 || points != std::floor(points) || points > 1000)
      fail(source, where + ": \"points\" must be an integer in 2 .. 1000");
    stage.iterations = static_cast<int>(it);
    stage.points = static_cast<int>(points);
    stage.kernel = named_value(st, "kernel", stage.kernel, orientation_kernel_from_string,
                               "\"varifold\" or \"current\"", source, where);
    stage.sum_method = named_value(st, "sum_method", stage.sum_method, sum_method_from_string,
                                   "auto, dense, truncated, clustered or clustered+truncated", source, where);
    prev_points = stage.points;
    s.stages.push_back(stage);
    ++index;
  }
  return s;
}

// The family's schedule objects of builtin_schedules.json, in the file's order.
const json& builtin_family(ScheduleFamily family) {
  static const json all = json::parse(detail::builtin_schedules_json());
  return all.at(family == ScheduleFamily::Latent ? "latent" : "matching");
}

}  // namespace

Schedule parse_schedule(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    std::string msg = e.what();
    for (auto& c : msg)
      if (c == '\n') c = ' ';
    fail(source, "invalid JSON (" + msg + ")");
  }
  return schedule_from_json(doc, source);
}

std::string with_current_stage_keys(const std::string& json_text) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception&) {
    return json_text;  // not JSON: parse_schedule says so with its source
  }
  if (doc.is_object() && doc.contains("stages") && doc["stages"].is_array())
    for (json& st : doc["stages"]) {
      if (!st.is_object()) continue;
      for (const auto& [old_key, new_key] : renamed_stage_keys())
        if (st.contains(old_key) && !st.contains(new_key)) {
          st[new_key] = st[old_key];
          st.erase(old_key);
        }
    }
  return doc.dump();
}

json schedule_json(const Schedule& s) {
  json doc;
  doc["name"] = s.name;
  doc["description"] = s.description;
  doc["sigma_unit"] = s.sigma_unit == SigmaUnit::Diagonal ? "diagonal" : "metres";
  doc["stages"] = json::array();
  for (const auto& st : s.stages)
    doc["stages"].push_back({{"sigma", st.sigma},
                             {"lambda", st.lambda},
                             {"kernel", to_string(st.kernel)},
                             {"sum_method", to_string(st.sum_method)},
                             {"iterations", st.iterations},
                             {"points", st.points},
                             {"tolerance", st.tolerance}});
  return doc;
}

std::string to_json(const Schedule& s) { return schedule_json(s).dump(2) + "\n"; }

const std::vector<std::string>& builtin_schedule_names(ScheduleFamily family) {
  static const auto names_of = [](ScheduleFamily f) {
    std::vector<std::string> n;
    for (const json& schedule : builtin_family(f)) n.push_back(schedule.at("name").get<std::string>());
    return n;
  };
  static const std::vector<std::string> matching = names_of(ScheduleFamily::Matching);
  static const std::vector<std::string> latent = names_of(ScheduleFamily::Latent);
  return family == ScheduleFamily::Latent ? latent : matching;
}

Schedule builtin_schedule(const std::string& name, ScheduleFamily family) {
  for (const json& schedule : builtin_family(family))
    if (schedule.at("name") == name) return schedule_from_json(schedule, "built-in schedule " + name);
  std::string known;
  for (const auto& n : builtin_schedule_names(family)) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown schedule \"" + name + "\" (built-in: " + known +
                   "; or give a JSON file)");
}

Schedule load_schedule(const std::string& name_or_path) {
  for (const auto& n : builtin_schedule_names())
    if (n == name_or_path) return builtin_schedule(n);
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) {
    if (name_or_path.find('/') == std::string::npos &&
        name_or_path.find(".json") == std::string::npos)
      return builtin_schedule(name_or_path);  // throws: unknown name, lists the built-ins
    throw InputError(name_or_path + ": cannot open schedule file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_schedule(ss.str(), name_or_path);
}

}  // namespace baresa
