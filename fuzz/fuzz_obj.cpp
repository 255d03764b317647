// libFuzzer target: the OBJ reader on arbitrary bytes (seeds: tests/assets/*.obj).
#include <baresa/core/mesh_io.hpp>
#include <sstream>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::Mesh m = baresa::read_obj(in, "fuzz.obj");
    // What the reader returns is a valid mesh.
    baresa::validate(m, "fuzz.obj");
  });
  return 0;
}
