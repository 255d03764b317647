// A diverging colour map is centred on zero: white (its middle control colour) is 0 whenever
// the range contains it, whatever the asymmetry of the range.
#include <doctest/doctest.h>

#include <baresa/render/render.hpp>
#include <cstdlib>

using namespace baresa;

TEST_CASE("coolwarm: 0 is the neutral middle colour on an asymmetric range; viridis stays linear") {
  Eigen::VectorXd v(5);
  v << -1.0, -0.5, 0.0, 1.5, 3.0;
  const VertexColors c = colormap(v, -1.0, 3.0, "coolwarm");
  // Control colours of the map (Moreland cool-warm at 0, 1/4, 1/2, 3/4, 1).
  const int expect[5][3] = {{59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123}, {180, 4, 38}};
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) CHECK(static_cast<int>(c(i, k)) == expect[i][k]);
  CHECK(colormap_position(0.0, -1.0, 3.0, "coolwarm") == 0.5);
  CHECK(colormap_position(-0.25, -1.0, 3.0, "coolwarm") == doctest::Approx(0.375));
  CHECK(colormap_position(0.75, -1.0, 3.0, "coolwarm") == doctest::Approx(0.625));
  // A range without 0, and a sequential map: linear in the value.
  CHECK(colormap_position(2.0, 1.0, 3.0, "coolwarm") == doctest::Approx(0.5));
  CHECK(colormap_position(0.0, -1.0, 3.0, "viridis") == doctest::Approx(0.25));
  CHECK(colormap_position(9.0, -1.0, 3.0, "coolwarm") == 1.0);  // clamped
  CHECK(colormap_position(-9.0, -1.0, 3.0, "coolwarm") == 0.0);
}

TEST_CASE("a colour bar of a centred diverging map shows white at its middle row") {
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.colorbar = true;
  o.colorbar_colormap = "coolwarm";
  o.colorbar_range = {-1.0, 3.0};
  o.colorbar_unit = "mm";
  Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  const Image img = render({m}, o);
  // The bar spans 10 % .. 90 % of the height; its middle row is the map's middle colour.
  bool found = false;
  for (int x = img.width / 2; x < img.width && !found; ++x) {
    const unsigned char* p = img.pixel(x, img.height / 2);
    found = std::abs(p[0] - 221) <= 3 && std::abs(p[1] - 221) <= 3 && std::abs(p[2] - 221) <= 3;
  }
  CHECK(found);
}
