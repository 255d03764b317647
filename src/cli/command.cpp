#include "cli/command.hpp"

#include <baresa/core/progress.hpp>
#include <cmath>
#include <cstdlib>

namespace baresa::cli {

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

Args::Args(std::vector<std::string> tokens) : tokens_(std::move(tokens)), used_(tokens_.size(), false) {}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (size_t i = 0; i < tokens_.size(); ++i)
    if (!used_[i] && tokens_[i] == name) used_[i] = found = true;
  return found;
}

std::optional<std::string> Args::option(const std::string& name) {
  std::optional<std::string> value;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (tokens_[i] == name) {
      if (i + 1 >= tokens_.size()) throw UsageError(name + " needs a value");
      used_[i] = used_[i + 1] = true;
      value = tokens_[i + 1];
      ++i;
    } else if (tokens_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      value = tokens_[i].substr(name.size() + 1);
    }
  }
  return value;
}

std::string Args::option(const std::string& name, const std::string& fallback) {
  auto v = option(name);
  return v ? *v : fallback;
}

double Args::number(const std::string& name, double fallback) {
  auto v = option(name);
  return v ? parse_double(*v, name) : fallback;
}

long long Args::integer(const std::string& name, long long fallback) {
  auto v = option(name);
  return v ? parse_integer(*v, name) : fallback;
}

std::string Args::required(const std::string& name) {
  auto v = option(name);
  if (!v) throw UsageError("missing required option " + name);
  return *v;
}

std::vector<std::string> Args::positionals() {
  std::vector<std::string> out;
  for (size_t i = 0; i < tokens_.size(); ++i)
    if (!used_[i] && (tokens_[i].rfind("--", 0) != 0 || tokens_[i] == "-")) {
      used_[i] = true;
      out.push_back(tokens_[i]);
    }
  return out;
}

void Args::finish() {
  for (size_t i = 0; i < tokens_.size(); ++i)
    if (!used_[i]) throw UsageError("unknown argument '" + tokens_[i] + "' (see --help)");
}

CommonOptions common_options(Args& args) {
  CommonOptions o;
  o.json = args.flag("--json");
  o.quiet = args.flag("--quiet");
  o.device = args.option("--device", "");
  if (o.quiet) set_progress_enabled(false);
  if (!o.device.empty()) setenv("BARESA_DEVICE", o.device.c_str(), 1);
  return o;
}

double parse_double(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError(what + ": expected a number, got '" + text + "'");
  return v;
}

long long parse_integer(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') throw UsageError(what + ": expected an integer, got '" + text + "'");
  return v;
}

}  // namespace baresa::cli
