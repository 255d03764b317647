#include <doctest/doctest.h>

#include <array>
#include <baresa/core/deterministic_random.hpp>
#include <cmath>

using namespace baresa;

TEST_CASE("DeterministicRandom is mt19937_64 with fixed conversions") {
  // The first output of mt19937_64 seeded with 5489 is 14514284786278117030 (standard).
  DeterministicRandom r(5489);
  CHECK(r.uniform() == static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
  DeterministicRandom a(42), b(42);
  for (int i = 0; i < 100; ++i) CHECK(a.normal() == b.normal());
  DeterministicRandom g(1);
  const int n = 200000;
  double s = 0, s2 = 0, u = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.normal();
    s += x;
    s2 += x * x;
    const double v = g.uniform();
    CHECK_MESSAGE((v >= 0 && v < 1), "uniform out of [0, 1)");
    u += v;
  }
  CHECK(std::abs(s / n) < 0.01);
  CHECK(std::abs(std::sqrt(s2 / n) - 1) < 0.01);
  CHECK(std::abs(u / n - 0.5) < 0.005);
  std::array<int, 3> counts{0, 0, 0};
  for (int i = 0; i < 3000; ++i) ++counts[g.below(3)];
  for (int c : counts) CHECK(std::abs(c - 1000) < 120);
}
