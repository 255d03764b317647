#pragma once
// The message of the InputError a call throws ("" when it throws none): what the option-range
// tests compare with the library's text.
#include <baresa/core/error.hpp>

#include <functional>
#include <string>

namespace baresa::test {

inline std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace baresa::test
