#pragma once
// The check of the parametrised BVP between a body and a slightly re-posed copy, shared by the
// MakeHuman and mannequin suites: two levels (N = 3, then 5), at most 150 L-BFGS iterations a
// level at relative gradient tolerance 1e-4; every level's gradient norm ends below 1e-3 of its
// start, the path's ends are the given meshes exactly and its energy is below the straight path's.
#include <doctest/doctest.h>

#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <memory>

namespace baresa::match_test {

// The geodesic from `from` to `to`, after the checks above (for the caller's further checks).
inline GeodesicResult checked_reposed_bvp(const std::shared_ptr<H2Metric>& metric, const Vertices& from,
                                          const Vertices& to) {
  GeodesicOptions opt;
  opt.points = {3, 5};
  opt.progress = false;
  opt.lbfgs.max_iterations = 150;
  opt.lbfgs.relative_gradient_tolerance = 1e-4;
  const GeodesicResult g = geodesic(metric, from, to, opt);
  REQUIRE(g.levels.size() == 2);
  for (const auto& lv : g.levels) {
    MESSAGE("N=" << lv.points << ": " << lv.solve.lbfgs.iterations << " it, |g| "
                 << lv.solve.lbfgs.gradient_norm << " of " << lv.solve.lbfgs.initial_gradient_norm
                 << " (" << lv.solve.lbfgs.stop_reason << ")");
    CHECK(lv.solve.lbfgs.gradient_norm <= 1e-3 * lv.solve.lbfgs.initial_gradient_norm);
  }
  CHECK((g.path.front() - from).norm() == 0.0);
  CHECK((g.path.back() - to).norm() == 0.0);
  MESSAGE("E geodesic " << g.energy << ", straight " << g.straight_energy);
  CHECK(g.energy < g.straight_energy);
  return g;
}

}  // namespace baresa::match_test
