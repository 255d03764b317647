#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <baresa/model/training.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <cmath>

#include "model/model_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
using model_test::mannequin;
using model_test::small_model;

namespace {

Vertices column(const Eigen::MatrixXd& B, Eigen::Index j) {
  return Eigen::Map<const Vertices>(B.col(j).data(), B.rows() / 3, 3);
}

// [G_q̄(b_i, b_j)] computed pair by pair with H2Metric::inner (not through the flat map the
// training uses), on the fp64 reference backend.
Eigen::MatrixXd inner_gram(const LatentModel& m, const Eigen::MatrixXd& B) {
  const H2Metric metric(m.faces(), m.num_vertices(), m.metric(), {Backend::Reference, Precision::Float64, ""});
  Eigen::MatrixXd G(B.cols(), B.cols());
  for (Eigen::Index i = 0; i < B.cols(); ++i)
    for (Eigen::Index j = i; j < B.cols(); ++j)
      G(i, j) = G(j, i) = metric.inner(m.template_mesh().V, column(B, i), column(B, j));
  return G;
}

// Smooth random deformation fields on the mannequin's template: sums of a few Gaussian bumps
// with random directions (real tangent vectors, not noise).
Eigen::MatrixXd random_fields(const Vertices& q, int count, std::uint64_t seed) {
  DeterministicRandom rng(seed);
  Eigen::MatrixXd S(3 * q.rows(), count);
  for (int k = 0; k < count; ++k) {
    Vertices h = Vertices::Zero(q.rows(), 3);
    for (int b = 0; b < 3; ++b) {
      const Eigen::RowVector3d c = q.row(static_cast<Eigen::Index>(rng.below(q.rows())));
      const Eigen::RowVector3d d(rng.normal(), rng.normal(), rng.normal());
      for (Eigen::Index i = 0; i < q.rows(); ++i)
        h.row(i) += 0.01 * d * std::exp(-(q.row(i) - c).squaredNorm() / (2 * 0.15 * 0.15));
    }
    S.col(k) = Eigen::Map<const Eigen::VectorXd>(h.data(), h.size());
  }
  return S;
}

}  // namespace

TEST_CASE("trained bases are G-orthonormal under H2Metric::inner; explained variance non-increasing") {
  const auto& t = small_model();
  const LatentModel& m = t.model;
  CHECK(m.pose_dims() == 20);
  CHECK(m.shape_dims() == 3);
  CHECK(t.report.pose_samples == 150);
  CHECK(t.report.pose_pairs == 190);
  const Eigen::MatrixXd G = inner_gram(m, m.basis());
  const double err = (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
  MESSAGE("max |Gram - I| over [pose | shape] = " << err);
  CHECK(err < 1e-8);
  for (const auto* ev : {&m.pose_explained_variance, &m.shape_explained_variance}) {
    REQUIRE(!ev->empty());
    double sum = 0;
    for (std::size_t i = 0; i < ev->size(); ++i) {
      CHECK((*ev)[i] > 0);
      if (i) CHECK((*ev)[i] <= (*ev)[i - 1]);
      sum += (*ev)[i];
    }
    CHECK(sum <= 1 + 1e-12);
  }
  // 20 pose directions of mannequin motions carry most of the frame differences' energy.
  double pose_sum = 0;
  for (double v : m.pose_explained_variance) pose_sum += v;
  CHECK(pose_sum > 0.9);
}

TEST_CASE("without --shape-orthogonal each basis is G-orthonormal on its own, and overlaps the other") {
  TrainingOptions o = model_test::small_options(8, 3);
  o.shape_orthogonal_to_pose = false;
  const LatentModel m = train_latent_model(mannequin(), model_test::small_data(), o);
  const Eigen::MatrixXd G = inner_gram(m, m.basis());
  const Eigen::MatrixXd Gp = G.topLeftCorner(8, 8), Gs = G.bottomRightCorner(3, 3);
  CHECK((Gp - Eigen::MatrixXd::Identity(8, 8)).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((Gs - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff() < 1e-8);
  // The paper's separate PCAs: identity changes are not G-orthogonal to pose changes.
  CHECK(G.topRightCorner(8, 3).cwiseAbs().maxCoeff() > 1e-3);
}

TEST_CASE("tangent PCA: second moments along the basis are the eigenvalues; the first direction is optimal") {
  const Mesh tmpl = body_template(mannequin());
  const H2Metric metric(tmpl.F, tmpl.V.rows(), {}, {Backend::Reference, Precision::Float64, ""});
  const Eigen::MatrixXd S = random_fields(tmpl.V, 12, 3);
  TangentPcaOptions po;
  po.max_dims = 12;
  po.progress = false;
  const TangentPcaResult r = tangent_pca(metric, tmpl.V, S, po);
  REQUIRE(r.basis.cols() == 12);
  CHECK(r.rank == 12);
  double total = 0;
  for (int i = 0; i < 12; ++i) total += metric.inner(tmpl.V, column(S, i), column(S, i));
  CHECK(r.total_variance == doctest::Approx(total).epsilon(1e-10));
  // Σ_i G(v_i, b_k)² = λ_k, evaluated with inner().
  for (int k = 0; k < 12; ++k) {
    double moment = 0;
    for (int i = 0; i < 12; ++i) moment += std::pow(metric.inner(tmpl.V, column(S, i), column(r.basis, k)), 2);
    CHECK(moment == doctest::Approx(r.eigenvalues[k]).epsilon(1e-8));
    CHECK(r.explained_variance[k] == doctest::Approx(r.eigenvalues[k] / total).epsilon(1e-12));
  }
  double ev_sum = 0;
  for (double v : r.explained_variance) ev_sum += v;
  CHECK(ev_sum == doctest::Approx(1.0).epsilon(1e-9));  // full rank: everything explained
  // No G-unit direction (each sample normalised, random combinations) beats b_1.
  DeterministicRandom rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd c(12);
    for (int i = 0; i < 12; ++i) c[i] = trial < 12 ? (i == trial) : rng.normal();
    const Eigen::VectorXd u = S * c;
    const Vertices uv = Eigen::Map<const Vertices>(u.data(), tmpl.V.rows(), 3);
    const double norm2 = metric.inner(tmpl.V, uv, uv);
    double moment = 0;
    for (int i = 0; i < 12; ++i) moment += std::pow(metric.inner(tmpl.V, column(S, i), uv), 2);
    CHECK(moment / norm2 <= r.eigenvalues[0] * (1 + 1e-9));
  }
}

TEST_CASE("tangent PCA: orthogonal_to makes the result G-orthogonal to the given basis") {
  const Mesh tmpl = body_template(mannequin());
  const H2Metric metric(tmpl.F, tmpl.V.rows(), {}, {Backend::Reference, Precision::Float64, ""});
  TangentPcaOptions po;
  po.max_dims = 4;
  po.progress = false;
  const TangentPcaResult p = tangent_pca(metric, tmpl.V, random_fields(tmpl.V, 6, 7), po);
  po.orthogonal_to = &p.basis;
  po.max_dims = 5;
  const TangentPcaResult s = tangent_pca(metric, tmpl.V, random_fields(tmpl.V, 8, 8), po);
  CHECK(s.projected_out > 0);
  for (int i = 0; i < p.basis.cols(); ++i)
    for (int j = 0; j < s.basis.cols(); ++j)
      CHECK(std::abs(metric.inner(tmpl.V, column(p.basis, i), column(s.basis, j))) < 1e-9);
}

TEST_CASE("numerical rank: data spanning 3 directions gives 3 pose vectors and says so") {
  const Mesh tmpl = body_template(mannequin());
  const Eigen::MatrixXd D = random_fields(tmpl.V, 3, 21);
  DeterministicRandom rng(4);
  std::vector<std::vector<Vertices>> seqs(2);
  for (auto& s : seqs)
    for (int f = 0; f < 10; ++f) {
      Eigen::Vector3d c(rng.normal(), rng.normal(), rng.normal());
      const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(tmpl.V.data(), tmpl.V.size()) + D * c;
      s.push_back(Eigen::Map<const Vertices>(q.data(), tmpl.V.rows(), 3));
    }
  TrainingOptions o = model_test::small_options(10, 0);
  const LatentModel m = train_latent_model(tmpl, seqs, {}, o);
  CHECK(m.pose_dims() == 3);
  REQUIRE(m.notes.size() == 1);
  CHECK(m.notes[0].find("numerical rank 3") != std::string::npos);
  CHECK(m.notes[0].find("asked 10") != std::string::npos);
}

TEST_CASE("projection error of held-out frames decreases as n grows") {
  const auto& m = small_model().model;
  // Held out: fresh identities (seed 77) performing the test split.
  const auto& body = mannequin();
  const BodySequences held(body, draw_shapes(body, 2, 77), body.motion_selection("test"), 60.0, 30);
  std::vector<Vertices> frames;
  for (int s = 0; s < held.num_sequences(); ++s)
    for (const Vertices& v : held.frames(s, {5, 15, 25})) frames.push_back(v);
  const Eigen::VectorXd qbar = Eigen::Map<const Eigen::VectorXd>(m.template_mesh().V.data(), 3 * m.num_vertices());
  auto mean_error = [&](int n) {
    Eigen::MatrixXd B(3 * m.num_vertices(), n + m.shape_dims());
    B << m.pose_basis().leftCols(n), m.shape_basis();
    const Eigen::MatrixXd Q = B.colPivHouseholderQr().householderQ() * Eigen::MatrixXd::Identity(B.rows(), B.cols());
    double sum = 0;
    long count = 0;
    for (const Vertices& f : frames) {
      const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(f.data(), f.size()) - qbar;
      const Eigen::VectorXd r = d - Q * (Q.transpose() * d);
      for (Eigen::Index i = 0; i < m.num_vertices(); ++i, ++count) sum += r.segment<3>(3 * i).norm();
    }
    return sum / count;
  };
  double none = 0;
  for (const Vertices& f : frames) none += (f - m.template_mesh().V).rowwise().norm().mean();
  none /= frames.size();
  double previous = mean_error(0);
  MESSAGE("held-out mean vertex error: template " << none << " m, shape only " << previous << " m");
  for (int n : {2, 5, 10, 20}) {
    const double e = mean_error(n);
    MESSAGE("  n = " << n << ": " << e << " m");
    CHECK(e < previous);
    previous = e;
  }
  CHECK(previous < 0.6 * mean_error(0));
  CHECK(previous < none);
}

TEST_CASE("training is deterministic for a seed and changes with it") {
  const auto& a = small_model().model;
  const LatentModel b = train_latent_model(mannequin(), model_test::small_data(), model_test::small_options());
  CHECK(model_test::identical(a.pose_basis(), b.pose_basis()));
  CHECK(model_test::identical(a.shape_basis(), b.shape_basis()));
  TrainingOptions o = model_test::small_options();
  o.seed = 6;
  o.shape_dims = 0;
  const LatentModel c = train_latent_model(mannequin(), model_test::small_data(), o);
  CHECK(!model_test::identical(c.pose_basis(), a.pose_basis()));
}

TEST_CASE("training rejects inconsistent input") {
  const Mesh tmpl = body_template(mannequin());
  std::vector<std::vector<Vertices>> seqs = {{tmpl.V, tmpl.V}};
  TrainingOptions o = model_test::small_options(2, 1);
  CHECK_THROWS_AS(train_latent_model(tmpl, seqs, {}, o), InputError);  // shape basis without identities
  CHECK_THROWS_AS(train_latent_model(tmpl, seqs, {Vertices::Zero(5, 3)}, o), InputError);
  o.shape_dims = 0;
  CHECK_THROWS_AS(train_latent_model(tmpl, seqs, {}, o), InputError);  // no motion: zero variance
  std::vector<std::vector<Vertices>> bad = {{tmpl.V, Vertices::Zero(7, 3)}};
  CHECK_THROWS_AS(train_latent_model(tmpl, bad, {}, o), std::exception);
}

TEST_CASE("motion splits: the mannequin's fixed split, MakeHuman's from motions/index.json") {
  const auto& b = mannequin();
  const auto train = b.motion_selection("train"), test = b.motion_selection("test");
  CHECK(train == std::vector<std::string>{"jumping_jacks", "punching", "knees", "running_on_spot", "hips"});
  CHECK(test == std::vector<std::string>{"shake_arms", "chicken_wings", "one_leg_jump"});
  CHECK(train.size() + test.size() == b.motion_names().size());
  CHECK(b.motion_selection("hips,knees") == std::vector<std::string>{"hips", "knees"});
  CHECK_THROWS_AS(b.motion_selection("nonsense"), InputError);
  if (!test::have_makehuman()) return;
  const auto mh = synth::makehuman_motion_split(test::makehuman_dir(), "test");
  CHECK(mh == std::vector<std::string>{"chicken_wings", "cmu_01_01_d", "one_leg_jump", "shake_arms"});
  CHECK(synth::makehuman_motion_split(test::makehuman_dir(), "train").size() == 9);
}

TEST_CASE("training chooses the metric on the data unless a caller gives one, as train without --params does") {
  // eval and the demo train through the library's defaults: under the paper's weights the
  // latent geodesics leave the motion (docs/models.md), so the default must be the choice.
  CHECK(TrainingOptions{}.choose_metric);
}

TEST_CASE("training on a body with random motions: the sampler's motions join the data, the mannequin refuses them") {
  BodyTrainingData d;
  d.identities = 1;
  d.random_motions = 1;
  TrainingOptions o;
  o.pose_dims = 6;
  o.shape_dims = 0;
  o.max_samples = 40;
  o.choose_metric = false;
  o.progress = false;
  CHECK_THROWS_AS(train_latent_model(mannequin(), d, o), InputError);
  if (!test::have_makehuman()) return;
  const synth::BodySource mh = synth::open_body(test::makehuman_dir(), true);
  d.motions = "none";
  d.motion_seed = 4;
  TrainingReport rep;
  const LatentModel m = train_latent_model(mh, d, o, &rep);
  CHECK(m.pose_dims() == 6);
  // Only the random motion's frame pairs are available: its frames minus one.
  const synth::Motion mo = synth::PoseSampler::open(test::makehuman_dir()).motion(synth::motion_stream(4, 0), "x");
  CHECK(rep.pose_pairs == mo.num_frames() - 1);
  CHECK(m.provenance_json.find("random_s4_000") != std::string::npos);
  d.random_motions = 0;
  CHECK_THROWS_AS(train_latent_model(mh, d, o), InputError);  // --motions none and no random motions
}

TEST_CASE("check_body_training_data refuses, before any body is built, what train_latent_model would") {
  BodyTrainingData d;
  d.identities = 1;
  CHECK_NOTHROW(check_body_training_data("mannequin", d));  // the mannequin's train motions
  d.identities = 0;
  CHECK_THROWS_WITH_AS(check_body_training_data("mannequin", d), "train: identities must be between 1 and 100000, got 0",
                       InputError);
  d.identities = 1;
  d.random_motions = 2;  // the pose sampler needs a MakeHuman rig
  CHECK_THROWS_AS(check_body_training_data("mannequin", d), InputError);
  d.random_motions = 0;
  d.motions = "none";  // no data at all
  CHECK_THROWS_WITH_AS(check_body_training_data("mannequin", d), "train: no motions (motions none) and no random motions",
                       InputError);
  d.motions = "no_such_motion";
  CHECK_THROWS_AS(check_body_training_data("mannequin", d), InputError);
}
