#include <baresa/core/error.hpp>
#include <baresa/model/batch_files.hpp>
#include <cctype>

#include "core/json_input.hpp"

namespace baresa {

ClaimRecord parse_claim(const std::string& text) {
  std::size_t i = 0;
  auto space = [&] { return i < text.size() && std::isspace(static_cast<unsigned char>(text[i])); };
  const std::size_t host_begin = i;
  while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  const std::string host = text.substr(host_begin, i - host_begin);
  if (host.empty() || !space()) return {};
  while (space()) ++i;
  long long pid = 0;
  const std::size_t digits = i;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    if (pid > (1LL << 40)) return {};  // beyond any process id
    pid = pid * 10 + (text[i] - '0');
    ++i;
  }
  if (i == digits || pid <= 0) return {};
  while (space()) ++i;
  if (i != text.size()) return {};
  return {host, pid};
}

std::string claim_text(const std::string& host, long long pid) { return host + " " + std::to_string(pid) + "\n"; }

ResultRecord parse_result_record(const std::string& text, const std::string& path) {
  const nlohmann::json doc = json_input::parse_text(text, path);
  json_input::require_object(doc, path, "result.json");
  ResultRecord r;
  auto count = [&](const char* key) {
    const long long v = json_input::integer_field(doc, key, path);
    if (v < 0) throw InputError(path + ": \"" + std::string(key) + "\" is negative");
    return v;
  };
  auto number = [&](const char* key) {
    if (!doc.contains(key)) throw InputError(path + ": missing \"" + std::string(key) + "\"");
    return *json_input::optional_number(doc, key, path);
  };
  r.pose_dims = count("pose_dims");
  r.shape_dims = count("shape_dims");
  r.energy = number("energy");
  r.varifold = number("varifold");
  r.sqrt_varifold = number("sqrt_varifold");
  r.chamfer = number("chamfer");
  r.seconds = number("seconds");
  return r;
}

}  // namespace baresa
