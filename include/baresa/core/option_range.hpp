#pragma once
// Range checks of option values, one message form for every component that takes options:
// an InputError "WHAT: NAME must be between LO and HI, got V" (WHAT the component, e.g.
// "sequence", NAME the option struct's field, e.g. "window"). The library checks each options
// struct once, before any work; the CLI and Python pass their values through and report this
// message as it is.
#include <string>

namespace baresa {

// lo <= value <= hi.
void check_integer_range(const std::string& what, const std::string& name, long long value, long long lo,
                         long long hi);
// value >= lo.
void check_integer_at_least(const std::string& what, const std::string& name, long long value, long long lo);
// A finite value > 0.
void check_positive(const std::string& what, const std::string& name, double value);
// A finite value >= 0.
void check_non_negative(const std::string& what, const std::string& name, double value);
// A finite value with 0 < value <= hi.
void check_positive_at_most(const std::string& what, const std::string& name, double value, double hi);

}  // namespace baresa
