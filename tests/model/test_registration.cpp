// Latent code retrieval (model/registration.hpp) on the fixture model: a body decoded from a
// known code, re-meshed with another connectivity, noised and holed, comes back to its code.
#include <doctest/doctest.h>

#include <baresa/core/progress.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/scan/scan.hpp>

#include "model/latent_fixtures.hpp"

using namespace baresa;

namespace {

// A code with pose and shape parts of moderate size (deterministic).
Eigen::VectorXd known_code(const LatentModel& m, unsigned seed) {
  Eigen::VectorXd a(m.code_size());
  std::srand(seed);
  for (int i = 0; i < a.size(); ++i) a[i] = 0.8 * (std::rand() / double(RAND_MAX) - 0.5);
  return a;
}

double mean_vertex_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }

}  // namespace

TEST_CASE("register: a re-meshed, noised, holed decoded body is retrieved to <= 2 mm vertex error") {
  set_progress_enabled(false);
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd truth = known_code(model, 7);
  const Mesh body = model.decode_mesh(truth);
  ScanOptions so;
  so.voxel = 0.015;
  so.noise = 0.001;
  so.holes = 2;
  so.seed = 5;
  const Mesh scan = simulate_scan(body, so);
  REQUIRE(scan.V.rows() != body.V.rows());
  const double start_error = mean_vertex_error(model.template_mesh().V, body.V);

  RegistrationOptions ro;
  ro.progress = false;
  // The body is exactly in the model's span, so the tighter fit of latent-tight pays off.
  ro.schedule = load_latent_schedule("latent-tight");
  // The scan is in the model's frame: no pre-alignment, so the check measures retrieval alone
  // (the rigid pre-alignment's own bias is reported by bench/register_bench).
  ro.alignment = PreAlignment::None;
  const RegistrationResult r = register_scan(model, scan, ro);
  const double err = mean_vertex_error(r.registered_in_scan_frame().V, body.V);
  MESSAGE("template error " << start_error * 1e3 << " mm -> retrieved " << err * 1e3 << " mm, " << r.seconds
                            << " s; code error " << (r.code - truth).norm() << " of " << truth.norm());
  for (const auto& s : r.stages)
    MESSAGE("stage " << s.index << " sigma " << s.sigma << " it " << s.iterations << " D " << s.end_data << " E "
                     << s.energy << " " << s.stop_reason);
  CHECK(err <= 0.002);
  CHECK(r.path.front().norm() == 0.0);  // α_0 = 0, the template
  CHECK(r.path.size() == 5);
  CHECK(r.code.size() == model.code_size());
  CHECK_FALSE(r.alignment);
  CHECK(r.stages.size() == ro.schedule.stages.size());
}
