// libFuzzer target: the NPY reader and the (n, 3) vertex view on arbitrary bytes
// (seeds: tests/assets/*.npy).
#include <baresa/core/npy.hpp>
#include <sstream>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::NpyArray a = baresa::read_npy(in, "fuzz.npy");
    if (static_cast<std::int64_t>(a.data.size()) != a.size()) std::abort();
    if (a.shape.size() >= 1 && a.shape.size() <= 2) (void)a.matrix();
  });
  return 0;
}
