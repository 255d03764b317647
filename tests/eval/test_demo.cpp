// The demo's pipeline (eval/demo.hpp) on a small mannequin with direct bases and a short
// schedule: the figures it reports against independent recomputations, the transfer's closed
// forms, the folder it writes.
#include <baresa/core/error.hpp>
#include <baresa/eval/demo.hpp>
#include <baresa/render/image.hpp>
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace baresa;
using namespace baresa::eval;

namespace {

double mean_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }

const DemoResult& small_demo() {
  static const DemoResult result = [] {
    DemoOptions o;
    o.resolution = 800;
    o.direct_bases = true;
    o.progress = false;
    o.schedule.name = "test";
    ScheduleStage st;
    st.sigma = 0.2;
    st.lambda = 1e3;
    st.kernel = OrientationKernel::Varifold;
    st.iterations = 8;
    st.points = 2;
    o.schedule.stages = {st};
    return run_demo(o);
  }();
  return result;
}

}  // namespace

TEST_CASE("the demo refuses a resolution outside 800..20000 before any work") {
  DemoOptions o;
  o.resolution = 799;
  CHECK_THROWS_AS(check_demo_options(o), UsageError);
  o.resolution = 20001;
  CHECK_THROWS_AS(run_demo(o), UsageError);
  o.resolution = 800;
  CHECK_NOTHROW(check_demo_options(o));
}

TEST_CASE("the demo's registration figures are the errors of its meshes to the truths") {
  const DemoResult& r = small_demo();
  REQUIRE(r.subjects.size() == 2);
  REQUIRE(r.registrations.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const DemoSubject& s = r.subjects[i];
    const DemoRegistration& d = r.registrations[i];
    CHECK(s.truth.V.rows() == r.model.num_vertices());
    CHECK(d.error == doctest::Approx(mean_error(d.result.registered_in_scan_frame().V, s.truth.V)));
    CHECK(d.template_error == doctest::Approx(mean_error(r.model.template_mesh().V, s.truth.V)));
    // The model's best is the least-squares projection: its squared error is the least of any code's.
    const Vertices best = r.model.decode(r.model.encode(s.truth.V));
    CHECK(d.best_error == doctest::Approx(mean_error(best, s.truth.V)));
    const double best_sq = (best - s.truth.V).squaredNorm();
    CHECK(best_sq <= (r.model.decode(d.result.code) - s.truth.V).squaredNorm() + 1e-12);
    CHECK(best_sq <= (r.model.template_mesh().V - s.truth.V).squaredNorm() + 1e-12);
  }
  CHECK(r.subjects[0].motion != r.subjects[1].motion);
}

TEST_CASE("the demo's transfer starts at scan a's registration and its truth at a's body") {
  const DemoResult& r = small_demo();
  const DemoTransfer& t = r.transfer;
  REQUIRE(t.frames.size() == 8);
  REQUIRE(t.codes.size() == 8);
  CHECK(t.motion == r.subjects[0].motion);
  CHECK(t.first_frame == r.subjects[0].frame);
  // β + (α_0 − α_0) = β: the first transferred frame is a's registration, its truth a's truth.
  CHECK((t.codes[0] - r.registrations[0].result.code).norm() < 1e-9);
  CHECK((t.truth[0] - r.subjects[0].truth.V).norm() < 1e-9);
  CHECK(t.errors[0] == doctest::Approx(r.registrations[0].error));
  double sum = 0.0;
  for (std::size_t k = 0; k < t.frames.size(); ++k) {
    CHECK(t.errors[k] == doctest::Approx(mean_error(t.frames[k].V, t.truth[k])));
    sum += t.errors[k];
  }
  CHECK(t.mean_error() == doctest::Approx(sum / 8));
}

TEST_CASE("the demo writes its folder: meshes, codes, a labelled sheet, the summary of its figures") {
  DemoResult r = small_demo();
  const std::string dir = test::scratch_dir("eval-demo") + "/out";
  std::filesystem::create_directories(dir);
  write_demo(dir, "shown/demo", r);
  for (const char* f : {"model/model.json", "scan_a.ply", "scan_b.ply", "truth_a.obj", "truth_b.obj",
                        "interpolation/frame_000.obj", "interpolation/frame_007.obj", "interpolation/codes.npy",
                        "transfer/frame_007.obj", "transfer/codes.npy", "contact_sheet.png", "summary.json"})
    CHECK_MESSAGE(std::filesystem::exists(dir + "/" + f), f);
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  CHECK(s["contact_sheet"] == "shown/demo/contact_sheet.png");
  REQUIRE(s["registration"].size() == 2);
  CHECK(s["registration"][1]["mean_vertex_error_mm"].get<double>() ==
        doctest::Approx(1e3 * r.registrations[1].error));
  CHECK(s["registration"][0]["model_projection_error_mm"].get<double>() ==
        doctest::Approx(1e3 * r.registrations[0].best_error));
  CHECK(s["transfer"]["mean_vertex_error_mm"].get<double>() == doctest::Approx(1e3 * r.transfer.mean_error()));
  CHECK(s["seconds"]["total"].get<double>() >= s["seconds"]["computation"].get<double>());
  const Image sheet = demo_contact_sheet(r);
  CHECK(sheet.width == 1800);
  CHECK(sheet.height == 1280);
}
