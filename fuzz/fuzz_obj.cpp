// libFuzzer target: the OBJ reader on arbitrary bytes (seeds: tests/assets/*.obj).
#include <baresa/core/mesh_io.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return baresa::fuzz::fuzz_mesh_reader(
      data, size, [](std::istream& in, const char* name) { return baresa::read_obj(in, name); }, "fuzz.obj");
}
