// color_by_scalars: one colour range over every mesh, centred for a diverging map, the bar in
// its unit and labelled by the scalar file.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/render/scalar_coloring.hpp>
#include <filesystem>

#include "test_support.hpp"

namespace {

baresa::Mesh triangle() {
  baresa::Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

}  // namespace

TEST_CASE("color_by_scalars: the range spans every mesh, a diverging map is centred, the bar is in the unit") {
  const std::string d = baresa::test::scratch_dir("scalar-coloring");
  const std::string a = d + "/a.npy", b = d + "/b.npy";
  baresa::write_npy(a, Eigen::MatrixXd(Eigen::Vector3d(0.001, 0.002, 0.003)));
  baresa::write_npy(b, Eigen::MatrixXd(Eigen::Vector3d(-0.004, 0.0, 0.001)));
  const std::vector<baresa::Mesh> meshes{triangle(), triangle(), triangle()};

  baresa::ScalarColoringOptions o;
  o.files = {a, "", b};
  o.unit = "mm";
  baresa::RenderOptions picture;
  const baresa::ScalarColoring c = baresa::color_by_scalars(meshes, o, picture);
  CHECK(c.range[0] == doctest::Approx(-0.004));
  CHECK(c.range[1] == doctest::Approx(0.003));
  CHECK(picture.colorbar_range[0] == doctest::Approx(-4.0));  // metres shown in mm
  CHECK(picture.colorbar_range[1] == doctest::Approx(3.0));
  CHECK(picture.colorbar_label == "a.npy, mm");
  REQUIRE(c.colors.size() == 3);
  CHECK(c.colors[0].rows() == 3);
  CHECK(c.colors[1].rows() == 0);  // no scalars: the base colour
  // The smallest value takes the map's first colour, the largest its last.
  CHECK(c.colors[2].row(0) == baresa::colormap(Eigen::VectorXd::Constant(1, 0.0), 0, 1).row(0));
  CHECK(c.colors[0].row(2) == baresa::colormap(Eigen::VectorXd::Constant(1, 1.0), 0, 1).row(0));

  o.colormap = "coolwarm";  // diverging: [-m, m], m = max |value|
  const baresa::ScalarColoring centred = baresa::color_by_scalars(meshes, o, picture);
  CHECK(centred.range[0] == doctest::Approx(-0.004));
  CHECK(centred.range[1] == doctest::Approx(0.004));
  o.range = std::array<double, 2>{0.0, 0.01};  // a given range wins
  o.label = "error";
  CHECK(baresa::color_by_scalars(meshes, o, picture).range[1] == 0.01);
  CHECK(picture.colorbar_label == "error");

  o.files = {a, b};
  CHECK_THROWS_AS(baresa::color_by_scalars(meshes, o, picture), baresa::InputError);
  o.files = {a, "", b};
  o.range = std::array<double, 2>{1.0, 1.0};
  CHECK_THROWS_AS(baresa::color_by_scalars(meshes, o, picture), baresa::InputError);
  CHECK(baresa::length_unit_factor("cm") == 100.0);
  CHECK_THROWS_WITH_AS(baresa::length_unit_factor("ft", "--unit"),
                       "--unit: expected m, cm or mm (the scalars are lengths in metres), got 'ft'",
                       baresa::InputError);
  std::filesystem::remove_all(d);
}
