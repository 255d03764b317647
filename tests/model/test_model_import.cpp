// import_latent_model: a model from a template and NPY bases made elsewhere.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/model_import.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

TEST_CASE("import_latent_model: the bases' columns, the metric, the files in the provenance, the note") {
  const std::string d = baresa::test::scratch_dir("model-import");
  baresa::Mesh tmpl;
  tmpl.V.resize(4, 3);
  tmpl.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tmpl.F.resize(4, 3);
  tmpl.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  baresa::write_mesh(d + "/t.obj", tmpl);
  Eigen::MatrixXd pose = Eigen::MatrixXd::Zero(12, 2);  // two pose vectors, as (3V) x k columns
  pose(0, 0) = 1.0;
  pose(5, 1) = 2.0;
  baresa::write_npy(d + "/pose.npy", baresa::basis_to_npy(pose));
  baresa::ModelImportFiles f;
  f.template_mesh = d + "/t.obj";
  f.pose_basis = d + "/pose.npy";
  f.metric.a0 = 3.0;
  const baresa::LatentModel m = baresa::import_latent_model(f);
  CHECK(m.pose_dims() == 2);
  CHECK(m.shape_dims() == 0);
  CHECK(m.metric().a0 == 3.0);
  Eigen::VectorXd alpha(2);
  alpha << 1.0, 1.0;
  const baresa::Vertices q = m.decode(alpha);  // q̄ + B α: vertex 0 x + 1, vertex 1 z + 2
  CHECK(q(0, 0) == doctest::Approx(1.0));
  CHECK(q(1, 2) == doctest::Approx(2.0));
  const auto prov = nlohmann::json::parse(m.provenance_json);
  CHECK(prov["command"] == "baresa model import");
  CHECK(prov["data"]["pose_basis"] == d + "/pose.npy");
  CHECK(prov["data"]["shape_basis"].is_null());
  CHECK(prov["date"].get<std::string>().size() == 20);  // YYYY-MM-DDTHH:MM:SSZ
  REQUIRE(m.notes.size() == 1);
  CHECK(m.notes[0].find("not checked for G-orthonormality") != std::string::npos);

  f.pose_basis.reset();
  CHECK_THROWS_AS(baresa::import_latent_model(f), baresa::InputError);  // no basis at all
  f.shape_basis = d + "/t.obj";                                         // not an NPY basis
  CHECK_THROWS_AS(baresa::import_latent_model(f), baresa::InputError);
  std::filesystem::remove_all(d);
}

TEST_CASE("total_explained_variance is the sum of the fractions") {
  CHECK(baresa::total_explained_variance({}) == 0.0);
  CHECK(baresa::total_explained_variance({0.5, 0.25, 0.125}) == doctest::Approx(0.875));
}
