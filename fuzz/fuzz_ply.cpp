// libFuzzer target: the PLY reader (ASCII and both binary byte orders) on arbitrary bytes
// (seeds: tests/assets/*.ply).
#include <baresa/core/mesh_io.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return baresa::fuzz::fuzz_mesh_reader(
      data, size, [](std::istream& in, const char* name) { return baresa::read_ply(in, name); }, "fuzz.ply");
}
