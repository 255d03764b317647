// libFuzzer target: the files a resumed `baresa register` batch reads back. The input is split
// at the separator line "\n=====\n" into a claim file's text and a result.json; parse_claim
// must return a record that prints and parses back to itself (or the empty record), and
// parse_result_record must return finite numbers or throw InputError. Seeds:
// fuzz/corpus/fuzz_batch_files.
#include <baresa/model/batch_files.hpp>
#include <cmath>
#include <string_view>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t sep = all.find("\n=====\n");
  const std::string claim(all.substr(0, sep));
  const std::string result(sep == std::string_view::npos ? std::string_view() : all.substr(sep + 7));

  const baresa::ClaimRecord c = baresa::parse_claim(claim);
  if (c.host.empty() != (c.pid == 0)) std::abort();
  if (!c.host.empty()) {
    const baresa::ClaimRecord again = baresa::parse_claim(baresa::claim_text(c.host, c.pid));
    if (again.host != c.host || again.pid != c.pid || c.pid < 0) std::abort();
  }
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::ResultRecord r = baresa::parse_result_record(result, "result.json");
    for (double v : {r.energy, r.varifold, r.sqrt_varifold, r.chamfer, r.seconds})
      if (!std::isfinite(v)) std::abort();
    if (r.pose_dims < 0 || r.shape_dims < 0) std::abort();
  });
  return 0;
}
