// The unexplained part of a scan (model/unexplained_scan.hpp) against closed forms.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/model/unexplained_scan.hpp>
#include <cmath>

using namespace baresa;

namespace {
// The rectangle [x0, x1] × [0, 1] at height z, two triangles.
Mesh rectangle(double x0, double x1, double z) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << x0, 0, z, x1, 0, z, x1, 1, z, x0, 1, z;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}
}  // namespace

TEST_CASE("unexplained scan: a body parallel at height h explains all of the scan within d > h and none within d < h") {
  const Mesh scan = rectangle(0, 1, 0), body = rectangle(-1, 2, 0.05);
  CHECK(unexplained_scan(scan, body, 0.06).fraction == 0.0);
  CHECK(unexplained_scan(scan, body, 0.04).fraction == 1.0);
  CHECK(unexplained_scan(scan, scan, 1e-9).fraction == 0.0);
}

TEST_CASE("unexplained scan: a body covering the left half of the scan leaves the area beyond x = 0.5 + d") {
  // Scan [0,1]², body [0,0.5] × [0,1] in its plane: a scan point at x > 0.5 lies x − 0.5 from
  // the body, so u(d) = 1 − (0.5 + d) = 0.5 − d (area-uniform samples: binomial error
  // sqrt(u (1 − u) / K) ≈ 0.0035 at K = 20000).
  const Mesh scan = rectangle(0, 1, 0), body = rectangle(0, 0.5, 0);
  for (double d : {0.05, 0.1, 0.3}) {
    const UnexplainedScan u = unexplained_scan(scan, body, d);
    CHECK(u.samples == 20000);
    CHECK(u.distance == d);
    CHECK(std::abs(u.fraction - (0.5 - d)) < 0.015);
  }
  // Only the scan is measured against the body: the body's part the scan lacks costs nothing.
  CHECK(unexplained_scan(body, scan, 0.01).fraction == 0.0);
}

TEST_CASE("unexplained scan: a distance that is not positive, or a body without faces, is an input error") {
  const Mesh scan = rectangle(0, 1, 0);
  CHECK_THROWS_AS(unexplained_scan(scan, scan, 0.0), InputError);
  CHECK_THROWS_AS(unexplained_scan(scan, scan, std::nan("")), InputError);
  CHECK_THROWS_AS(unexplained_scan(scan, Mesh{scan.V, Faces()}, 0.1), InputError);
}
