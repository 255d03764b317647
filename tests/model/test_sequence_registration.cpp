// Sequence registration with a TRAINED low-resolution MakeHuman model (the setup of
// test_registration_makehuman.cpp): a held-out identity in six frames of a test motion at 30 fps,
// re-meshed, noised and holed; frame 2 loses its left arm (every scan face beyond 20 cm of the
// body's outermost left point is cut), frame 4 is missing. The temporal term must pull the cut
// frame back to its neighbours' pose (with it removed, the sequence is a chain of warm-started
// independent fits, compared in the same test), bridge the missing frame, and keep one shape.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>

#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/model_floor.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <nlohmann/json.hpp>

#include "model/makehuman_low_model.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

struct SequenceCase {
  LatentModel model;
  std::vector<Mesh> truths;
  std::vector<std::optional<Mesh>> scans;
};

const SequenceCase& sequence_case() {
  static const SequenceCase c = [] {
    SequenceCase out;
    const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
    out.model = test::trained_low_res_model();
    DeterministicRandom rng(4242);  // a fresh identity
    const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
    const synth::Motion m = body.motion("chicken_wings", 30.0);
    for (int k = 0; k < 6; ++k) {
      const Mesh truth = synth::pose_body(body.model, shape, m.frames[k]).mesh;
      ScanOptions so;
      so.voxel = 0.02;
      so.noise = 0.001;
      so.holes = 2;
      so.seed = 9 + k;
      Mesh scan = simulate_scan(truth, so);
      if (k == 2) {  // the left arm cut off (+X is the body's left)
        const double cut = scan.V.col(0).maxCoeff() - 0.20;
        std::vector<int> keep;
        for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
          double x = 0;
          for (int j = 0; j < 3; ++j) x += scan.V(scan.F(f, j), 0) / 3.0;
          if (x < cut) keep.push_back(static_cast<int>(f));
        }
        Faces F(keep.size(), 3);
        for (std::size_t i = 0; i < keep.size(); ++i) F.row(i) = scan.F.row(keep[i]);
        scan.F = F;
      }
      out.truths.push_back(truth);
      if (k == 4) out.scans.push_back(std::nullopt);
      else out.scans.push_back(scan);
    }
    return out;
  }();
  return c;
}

SequenceResult run(const SequenceCase& c, double temporal_weight, int window_iterations = SequenceOptions{}.window_iterations) {
  SequenceOptions so;
  so.window_iterations = window_iterations;
  so.registration = default_registration_options(c.model);
  so.registration.progress = std::getenv("TEST_PROGRESS") != nullptr;
  so.progress = so.registration.progress;
  so.temporal_weight = temporal_weight;
  so.fps = 30.0;
  so.search_ratio = 0;  // the test is about the temporal term, not the search
  return register_sequence(
      c.model, static_cast<int>(c.scans.size()),
      [&](int k) {
        SequenceFrame f;
        f.name = "frame " + std::to_string(k);
        f.scan = c.scans[k];
        if (!f.scan) f.problem = "missing";
        return f;
      },
      so);
}

double frame_error(const SequenceCase& c, const SequenceResult& r, int k) {
  return (r.frames[k].registration.registered_in_scan_frame().V - c.truths[k].V).rowwise().norm().mean();
}

}  // namespace

TEST_CASE("register_sequence: the path energy pulls a frame without its arm back to its neighbours, bridges a missing frame, shares the shape") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(std::getenv("TEST_PROGRESS") != nullptr);
  const SequenceCase& c = sequence_case();
  const SequenceResult tied = run(c, 10.0);  // a strong tie: what the term does, not its default
  const SequenceResult free = run(c, 0.0);
  REQUIRE(tied.frames.size() == 6);
  REQUIRE(tied.codes.rows() == 6);
  CHECK(tied.frames[4].status == "bridged");
  CHECK(tied.frames[2].status == "registered");
  for (int k = 0; k < 6; ++k)
    MESSAGE("frame " << k << ": tied " << 1e3 * frame_error(c, tied, k) << " mm, without the temporal term "
                     << 1e3 * frame_error(c, free, k) << " mm");
  const double cut_tied = frame_error(c, tied, 2), cut_free = frame_error(c, free, 2);
  // The cut frame: pulled back by its neighbours, not by the warm start alone (measured: 27 mm
  // against 33 mm without the temporal term).
  CHECK(cut_tied < cut_free - 0.004);
  // The missing frame lies between its neighbours (the path energy's interpolation), close to
  // the truth.
  CHECK(frame_error(c, tied, 4) < 0.030);
  const Eigen::VectorXd a3 = tied.codes.row(3).transpose(), a4 = tied.codes.row(4).transpose(),
                        a5 = tied.codes.row(5).transpose();
  CHECK((a4 - 0.5 * (a3 + a5)).norm() <= 0.25 * (a5 - a3).norm());
  // One body: every frame's shape part is the same code.
  for (int k = 1; k < 6; ++k)
    CHECK((c.model.shape_part(tied.codes.row(k).transpose()) - c.model.shape_part(tied.codes.row(0).transpose()))
              .norm() == doctest::Approx(0.0));
  // Smoother than the untied chain.
  MESSAGE("mean second difference: tied " << mean_second_difference(tied.codes) << ", untied "
                                          << mean_second_difference(free.codes));
  CHECK(mean_second_difference(tied.codes) < 0.6 * mean_second_difference(free.codes));
}

TEST_CASE("register_sequence: a frame's own solve from its prediction reaches the data level of the single-scan registration") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(std::getenv("TEST_PROGRESS") != nullptr);
  const SequenceCase& c = sequence_case();
  // No temporal term, no window solve, no search: every frame after the first is its own solve
  // from the prediction; the first is register_scan's, the level a frame must reach.
  const SequenceResult r = run(c, 0.0, 0);
  REQUIRE(r.frames.size() == 6);
  CHECK(r.frames[0].searched);
  const double level = r.frames[0].data;
  for (int k : {1, 3, 5}) {  // the whole scans (2 lost an arm, 4 is missing)
    const SequenceFrameResult& f = r.frames[k];
    MESSAGE("frame " << k << ": D/<T,T> " << f.data << " (predicted " << f.predicted_data << ", first frame " << level
                     << "), from sigma " << f.start_sigma << ", " << 1e3 * frame_error(c, r, k) << " mm");
    CHECK_FALSE(f.searched);
    // Coarse to fine from at most σ = 0.1 m (the frame's own solve ran).
    CHECK(f.start_sigma > 0.0);
    CHECK(f.start_sigma <= 0.1 + 1e-9);
    // Down to the schedule's last stage (its σ: the frames' data term), from the prediction to
    // near the single-scan registration's level.
    const auto& stages = f.registration.stages;
    REQUIRE_FALSE(stages.empty());
    CHECK(stages.back().stop_reason.rfind("frame", 0) == 0);
    CHECK(stages.back().sigma == doctest::Approx(r.frames[0].registration.stages.back().sigma));
    CHECK(f.data <= f.predicted_data);
    CHECK(f.data < 1.25 * level);
  }
}

TEST_CASE("heading_difference_degrees: the turn about the vertical between two alignments") {
  auto turn = [](double degrees) {
    SimilarityTransform g;
    g.rotation = Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return g;
  };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  CHECK(heading_difference_degrees(turn(20), turn(20), up) == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(heading_difference_degrees(turn(20), turn(-130), up) == doctest::Approx(-150.0));
  CHECK(heading_difference_degrees(turn(170), turn(-170), up) == doctest::Approx(20.0));  // wrapped
  CHECK(heading_difference_degrees(turn(-80), turn(90), up) == doctest::Approx(170.0));
  // A tilt about a horizontal axis after the turn changes little of the heading.
  SimilarityTransform tilted = turn(60);
  tilted.rotation = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix() * tilted.rotation;
  CHECK(heading_difference_degrees(turn(0), tilted, up) == doctest::Approx(60.0).epsilon(0.02));
}

TEST_CASE("register_sequence: one-camera frames are compared with the faces their camera sees, in every frame's own solve") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(std::getenv("TEST_PROGRESS") != nullptr);
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  const LatentModel& model = test::trained_low_res_model();
  DeterministicRandom rng(4343);  // a fresh identity
  const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
  const synth::Motion m = body.motion("chicken_wings", 30.0);
  std::vector<Mesh> truths, scans;
  for (int k = 0; k < 4; ++k) {
    truths.push_back(synth::pose_body(body.model, shape, m.frames[20 + k]).mesh);
    ScanOptions so;
    so.voxel = 0.02;
    so.noise = 0.001;
    so.partial = true;
    so.cameras = 1;
    so.seed = 70 + k;
    scans.push_back(simulate_scan(truths.back(), so));
  }
  SequenceOptions so;
  so.registration = default_registration_options(model);
  so.registration.progress = std::getenv("TEST_PROGRESS") != nullptr;
  so.progress = so.registration.progress;
  so.fps = 30.0;
  so.search_ratio = 0;  // every frame after the first its own solve (the part under test)
  // Both sequences go on from frame 0 at the model's floor (the truth's projection, a resumed
  // prefix), so they differ only in how frames 1-3 are compared in their own and the window's
  // solves (frame 0's registration is register_scan's, tested on its own).
  const eval::ModelFloor floor0 = eval::model_floor(model, truths[0].V);
  SequencePrefix prefix;
  prefix.codes = {floor0.code};
  SimilarityTransform g0;
  g0.rotation = floor0.rotation;
  g0.translation = floor0.translation;
  prefix.scan_to_model = {g0};
  auto run_as = [&](ScanViewMode view) {
    SequenceOptions o = so;
    o.registration.view = view;
    return register_sequence(
        model, 4,
        [&](int k) {
          SequenceFrame f;
          f.name = "frame " + std::to_string(k);
          f.scan = scans[k];
          return f;
        },
        o, nullptr, prefix);
  };
  const SequenceResult one = run_as(ScanViewMode::Auto), whole = run_as(ScanViewMode::Whole);
  REQUIRE(one.frames.size() == 3);
  REQUIRE(whole.frames.size() == 3);
  auto error = [&](const SequenceFrameResult& f) {
    return (f.registration.registered_in_scan_frame().V - truths[f.index].V).rowwise().norm().mean();
  };
  const double first_error = floor0.mean_error;
  double one_mean = 0, whole_mean = 0;
  for (int j = 0; j < 3; ++j) {
    const double e1 = error(one.frames[j]), ew = error(whole.frames[j]);
    MESSAGE("one-camera frame " << one.frames[j].index << " (frame 0 at its floor " << 1e3 * first_error
                                << " mm, this frame's " << 1e3 * eval::model_floor(model, truths[one.frames[j].index].V).mean_error
                                << " mm): as one view "
                                << 1e3 * e1 << " mm, as a whole body " << 1e3 * ew << " mm");
    CHECK(one.frames[j].registration.single_view);
    CHECK_FALSE(whole.frames[j].registration.single_view);
    one_mean += e1 / 3.0, whole_mean += ew / 3.0;
  }
  // Compared by the faces its camera sees, a frame stays near the truth; compared as a whole
  // body, the charge on the unseen side pulls it off.
  CHECK(one_mean < 0.6 * whole_mean);
}

TEST_CASE("register_sequence: a searched frame keeps its search's retry, as register_scan reports it") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(std::getenv("TEST_PROGRESS") != nullptr);
  const SequenceCase& c = sequence_case();
  // The unexplained check at 4 mm (twice the noise), warning at any fraction: the first frame's
  // registration searches again (a small first bank, the calibrated retry bank after it).
  SequenceOptions so;
  so.window_iterations = 0;
  so.registration = default_registration_options(c.model);
  so.registration.progress = std::getenv("TEST_PROGRESS") != nullptr;
  so.registration.unexplained_distance = 0.004;
  so.registration.unexplained_warning = 1e-9;
  so.registration.search_bank = 8;
  so.progress = so.registration.progress;
  so.temporal_weight = 0.0;
  so.fps = 30.0;
  so.search_ratio = 0;
  const SequenceResult r = register_sequence(
      c.model, 2,
      [&](int k) {
        SequenceFrame f;
        f.name = "frame " + std::to_string(k);
        f.scan = c.scans[k];
        return f;
      },
      so);
  REQUIRE(r.frames.size() == 2);
  REQUIRE(r.frames[0].searched);
  const RegistrationResult alone = register_scan(c.model, *c.scans[0], so.registration);
  REQUIRE(alone.retry);
  const std::optional<RegistrationRetry>& t = r.frames[0].registration.retry;
  REQUIRE(t);
  CHECK(t->bank == alone.retry->bank);
  CHECK(t->taken == alone.retry->taken);
  CHECK(t->unexplained.fraction == doctest::Approx(alone.retry->unexplained.fraction));
  CHECK(t->winner_unexplained.fraction == doctest::Approx(alone.retry->winner_unexplained.fraction));
  // result.json of the frame carries it; the unsearched frame has none.
  const nlohmann::json doc = registration_report_json(c.model, r.frames[0].registration, so.registration,
                                                      make_latent_context(c.model), *c.scans[0]);
  CHECK(doc["retry"]["bank"].get<int>() == alone.retry->bank);
  CHECK_FALSE(r.frames[1].searched);
  CHECK_FALSE(r.frames[1].registration.retry);
}
