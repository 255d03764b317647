// libFuzzer target: latent code files of interpolate, extrapolate, transfer and generate
// (read_code_npy, read_codes_npy). Byte 0 gives the model's code size (1 + byte % 64); the
// rest is the .npy file. What is returned has that many finite entries per code. Seeds:
// fuzz/corpus/fuzz_code_npy.
#include <baresa/model/code_files.hpp>
#include <sstream>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int code_size = 1 + data[0] % 64;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  baresa::fuzz::expect_input_error_only([&] {
    std::istringstream in(bytes);
    const Eigen::VectorXd c = baresa::read_code_npy(in, "code.npy", code_size);
    if (c.size() != code_size || !c.allFinite()) std::abort();
  });
  baresa::fuzz::expect_input_error_only([&] {
    std::istringstream in(bytes);
    const auto codes = baresa::read_codes_npy(in, "codes.npy", code_size);
    if (codes.empty()) std::abort();
    for (const auto& c : codes)
      if (c.size() != code_size || !c.allFinite()) std::abort();
  });
  return 0;
}
