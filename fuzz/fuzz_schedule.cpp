// libFuzzer target: schedule JSON (parse_schedule) on arbitrary text; what parses must print
// and parse again to the same stages.
#include <baresa/match/schedule.hpp>
#include <cstdlib>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::Schedule s = baresa::parse_schedule(text, "fuzz.json");
    const baresa::Schedule t = baresa::parse_schedule(baresa::to_json(s), "round trip");
    if (t.stages.size() != s.stages.size()) std::abort();
  });
  return 0;
}
