#include <baresa/core/option_range.hpp>

#include <baresa/core/error.hpp>
#include <cmath>
#include <sstream>

namespace baresa {
namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

[[noreturn]] void refuse(const std::string& what, const std::string& name, const std::string& rule,
                         const std::string& got) {
  throw InputError(what + ": " + name + " must be " + rule + ", got " + got);
}

}  // namespace

void check_integer_range(const std::string& what, const std::string& name, long long value, long long lo,
                         long long hi) {
  if (value < lo || value > hi)
    refuse(what, name, "between " + std::to_string(lo) + " and " + std::to_string(hi), std::to_string(value));
}

void check_integer_at_least(const std::string& what, const std::string& name, long long value, long long lo) {
  if (value < lo) refuse(what, name, "at least " + std::to_string(lo), std::to_string(value));
}

void check_positive(const std::string& what, const std::string& name, double value) {
  if (!(value > 0) || !std::isfinite(value)) refuse(what, name, "a positive number", number_text(value));
}

void check_non_negative(const std::string& what, const std::string& name, double value) {
  if (!(value >= 0) || !std::isfinite(value)) refuse(what, name, "a number >= 0", number_text(value));
}

void check_positive_at_most(const std::string& what, const std::string& name, double value, double hi) {
  if (!(value > 0) || !(value <= hi))
    refuse(what, name, "above 0 and at most " + number_text(hi), number_text(value));
}

}  // namespace baresa
