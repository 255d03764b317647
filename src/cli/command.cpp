#include "cli/command.hpp"

#include <baresa/core/progress.hpp>
#include <algorithm>
#include <cmath>
#include <cerrno>
#include <climits>
#include <cstdlib>

namespace baresa::cli {

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

const char* commands_document();  // docs/commands.md (generated/commands_document.cpp)

std::string usage_text(const Command& command) {
  if (!command.usage.empty()) return command.usage;
  const std::string doc = commands_document();
  const auto at = doc.find("\n### baresa " + command.name + "\n");
  const auto open = at == std::string::npos ? at : doc.find("```text\n", at);
  const auto close = open == std::string::npos ? open : doc.find("\n```", open + 8);
  if (close == std::string::npos) return "usage: baresa " + command.name + " (docs/commands.md has no section)\n";
  return doc.substr(open + 8, close - open - 8) + "\n";
}

namespace {

// The conventional short forms; every other single-dash token is an unknown option.
const char* long_form(const std::string& token) {
  if (token == "-q") return "--quiet";
  if (token == "-o") return "--out";
  return nullptr;
}

bool looks_like_option(const std::string& t) { return t.size() > 1 && t[0] == '-'; }

std::string quoted(const std::string& t) { return "'" + t + "'"; }

}  // namespace

Args::Args(std::vector<std::string> tokens) : original_(std::move(tokens)) {
  tokens_ = original_;
  for (auto& t : tokens_)
    if (const char* l = long_form(t)) t = l;
  used_.assign(tokens_.size(), false);
}

bool Args::is_option_name(const std::string& token) const {
  return token.rfind("--", 0) == 0 || long_form(token) != nullptr;
}

void Args::note(const std::string& name) {
  if (std::find(asked_.begin(), asked_.end(), name) == asked_.end()) asked_.push_back(name);
}

bool Args::flag(const std::string& name) {
  note(name);
  int found = 0;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (tokens_[i] == name) {
      used_[i] = true;
      ++found;
    } else if (name.rfind("--", 0) == 0 && tokens_[i].rfind(name + "=", 0) == 0) {
      throw UsageError(name + " takes no value, got " + quoted(original_[i]));
    }
  }
  if (found > 1) throw UsageError(name + " given " + std::to_string(found) + " times");
  return found == 1;
}

std::optional<std::string> Args::option(const std::string& name) {
  note(name);
  std::optional<std::string> value;
  int found = 0;
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (tokens_[i] == name) {
      if (i + 1 >= tokens_.size() || used_[i + 1] || is_option_name(original_[i + 1]))
        throw UsageError(name + " needs a value");
      used_[i] = used_[i + 1] = true;
      value = tokens_[i + 1];
      ++found;
      ++i;
    } else if (tokens_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      value = tokens_[i].substr(name.size() + 1);
      ++found;
    }
  }
  if (found > 1) throw UsageError(name + " given " + std::to_string(found) + " times");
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

int Args::int_value(const std::string& name, int fallback) {
  auto v = option(name);
  if (!v) return fallback;
  const long long x = parse_integer(*v, name);
  if (x < INT_MIN || x > INT_MAX) throw UsageError(name + ": expected an integer, got '" + *v + "' (out of range)");
  return static_cast<int>(x);
}

std::string Args::required(const std::string& name) {
  auto v = option(name);
  if (!v) throw UsageError("missing required option " + name);
  return *v;
}

std::vector<std::string> Args::positionals() {
  std::vector<std::string> out;
  for (size_t i = 0; i < tokens_.size(); ++i)
    if (!used_[i] && !looks_like_option(original_[i])) {
      used_[i] = true;
      out.push_back(tokens_[i]);
    }
  return out;
}

void Args::finish() {
  for (size_t i = 0; i < tokens_.size(); ++i) {
    if (used_[i]) continue;
    if (looks_like_option(original_[i])) {
      const std::string& t = original_[i];
      throw UsageError("unknown option " + quoted(t.substr(0, t.find('='))) + " (see --help)");
    }
    throw UsageError("unexpected argument " + quoted(original_[i]) + " (see --help)");
  }
}

std::string Args::verb(const std::vector<std::string>& words) {
  if (tokens_.empty() || used_[0]) return {};
  if (std::find(words.begin(), words.end(), tokens_[0]) == words.end()) return {};
  used_[0] = true;
  return tokens_[0];
}

bool Args::given(const std::string& name) const {
  for (const auto& t : tokens_)
    if (t == name || t.rfind(name + "=", 0) == 0) return true;
  return false;
}

void Args::exclusive(const std::vector<std::string>& names) const {
  std::vector<std::string> present;
  for (const auto& n : names)
    if (given(n)) present.push_back(n);
  if (present.size() < 2) return;
  std::string list;
  for (size_t k = 0; k < present.size(); ++k)
    list += (k == 0 ? "" : k + 1 == present.size() ? " and " : ", ") + present[k];
  throw UsageError(list + " exclude each other");
}

void Args::needs(const std::string& name, const std::string& other) const {
  if (given(name) && !given(other)) throw UsageError(name + " needs " + other);
}

namespace {

// A bounded option value: "NAME: expected WHAT, got 'V'" outside [lo, hi].
long long integer_within(const std::optional<std::string>& v, const std::string& name, long long fallback,
                         long long lo, long long hi, const std::string& expected) {
  if (!v) return fallback;
  const long long x = parse_integer(*v, name);
  if (x < lo || x > hi) throw UsageError(name + ": expected " + expected + ", got " + quoted(*v));
  return x;
}

}  // namespace

long long Args::integer_in(const std::string& name, long long fallback, long long lo, long long hi) {
  return integer_within(option(name), name, fallback, lo, hi,
                        "an integer in " + std::to_string(lo) + " .. " + std::to_string(hi));
}

long long Args::integer_positive(const std::string& name, long long fallback) {
  return integer_within(option(name), name, fallback, 1, LLONG_MAX, "a positive integer (>= 1)");
}

long long Args::integer_nonnegative(const std::string& name, long long fallback) {
  return integer_within(option(name), name, fallback, 0, LLONG_MAX, "an integer >= 0");
}

double Args::number_nonnegative(const std::string& name, double fallback) {
  const std::optional<std::string> v = option(name);
  if (!v) return fallback;
  const double x = parse_double(*v, name);
  if (x < 0) throw UsageError(name + ": expected a number >= 0, got " + quoted(*v));
  return x;
}

void Args::retired(const std::string& old_name, const std::string& replacement) {
  if (given(old_name)) throw UsageError(old_name + " is now " + replacement + " (see --help)");
}

bool Args::truncation(bool fallback) {
  exclusive({"--truncate", "--dense"});
  const bool truncate = flag("--truncate");
  const bool dense = flag("--dense");
  return truncate ? true : dense ? false : fallback;
}

bool wants_help(const std::vector<std::string>& tokens) {
  for (const auto& t : tokens)
    if (t == "--help" || t == "-h") return true;
  return false;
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
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw UsageError(what + ": expected an integer, got '" + text + "'");
  return v;
}

}  // namespace baresa::cli
