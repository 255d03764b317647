// libFuzzer target: the PLY reader (ASCII and both binary byte orders) on arbitrary bytes
// (seeds: tests/assets/*.ply).
#include <baresa/core/mesh_io.hpp>
#include <sstream>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::Mesh m = baresa::read_ply(in, "fuzz.ply");
    baresa::validate(m, "fuzz.ply");
  });
  return 0;
}
