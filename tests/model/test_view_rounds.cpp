// The single-view rounds loop (src/model/view_rounds.hpp) that register_scan's stages and
// register_sequence's solves share: rounds of at most kSingleViewRound iterations until one
// converges or the iterations are spent.
#include <doctest/doctest.h>

#include <vector>

#include "model/view_rounds.hpp"

using namespace baresa;

namespace {
// The rounds' sizes and first flags when round i uses used[i] of its k (k when past the end).
struct Trace {
  std::vector<int> sizes;
  std::vector<bool> firsts;
  int returned = 0;
};
Trace run(int total, bool rounds, const std::vector<int>& used) {
  Trace t;
  t.returned = solve_in_view_rounds(total, rounds, [&](int k, bool first) {
    const std::size_t i = t.sizes.size();
    t.sizes.push_back(k);
    t.firsts.push_back(first);
    return i < used.size() ? used[i] : k;
  });
  return t;
}
}  // namespace

TEST_CASE("view rounds: a solve that never converges runs rounds of kSingleViewRound until its iterations are spent") {
  static_assert(kSingleViewRound == 10, "the sizes below assume rounds of 10");
  const Trace t = run(25, true, {});
  CHECK(t.sizes == std::vector<int>{10, 10, 5});
  CHECK(t.firsts == std::vector<bool>{true, false, false});
  CHECK(t.returned == 25);
}

TEST_CASE("view rounds: a round that uses fewer iterations than it was given converged and ends the solve") {
  const Trace t = run(40, true, {10, 3});
  CHECK(t.sizes == std::vector<int>{10, 10});
  CHECK(t.returned == 13);
}

TEST_CASE("view rounds: without rounds one solve of every iteration; with rounds and none, no solve") {
  const Trace one = run(40, false, {40});
  CHECK(one.sizes == std::vector<int>{40});
  CHECK(one.firsts == std::vector<bool>{true});
  CHECK(run(0, true, {}).sizes.empty());
}
