#pragma once
// The rounds of a solve against a single-view scan: the faces its camera sees change as the
// body turns and bends, so the solve runs at most kSingleViewRound L-BFGS iterations at a time,
// the seen faces chosen again from the body as it is before each round (each round a smooth
// problem), until a round converges or the iterations are spent. register_scan's stages and
// register_sequence's frame and window solves both run this one loop.
#include <algorithm>
#include <baresa/model/registration.hpp>

namespace baresa {

// `round(k, first)` runs at most k iterations (`first`: the first round) and returns the
// iterations it used; a round that used fewer than k converged, and ends the solve. With
// `rounds` false the solve is one round of all `total` iterations; with rounds and no
// iterations, none. Returns the iterations used.
template <class Round>
int solve_in_view_rounds(int total, bool rounds, Round&& round) {
  if (rounds && total <= 0) return 0;
  int done = 0, used = 0;
  do {
    const int k = rounds ? std::min(kSingleViewRound, total - done) : total;
    const int r = round(k, done == 0);
    used += r;
    done += k;
    if (r < k) break;  // converged within the round
  } while (rounds && done < total);
  return used;
}

}  // namespace baresa
