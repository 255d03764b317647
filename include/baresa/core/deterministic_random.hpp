#pragma once
// Random numbers that are bitwise reproducible for a seed on every platform: std::mt19937_64
// (fully specified by the standard) with our own conversions, because the standard
// distributions (std::normal_distribution, std::uniform_real_distribution) are
// implementation-defined.
#include <cstdint>
#include <random>

namespace baresa {

class DeterministicRandom {
 public:
  explicit DeterministicRandom(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1): the top 53 bits of one draw times 2^-53.
  double uniform();
  // Standard normal N(0, 1) by the Box-Muller transform; the second value of each pair is
  // kept for the next call.
  double normal();
  // Uniform integer in [0, n) (n > 0), by rejection so it is unbiased.
  std::uint64_t below(std::uint64_t n);

 private:
  std::mt19937_64 engine_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace baresa
