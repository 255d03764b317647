#pragma once
// Training of a latent model's bases (docs/theory.md §5.2, paper §3.1) by tangent PCA at the
// template q̄ (tangent_pca.hpp):
//
//   pose basis   frame-to-frame differences v = q_{t+1} - q_t of registered motion sequences,
//                at most max_samples of them drawn uniformly without replacement
//                (DeterministicRandom(seed)) from all pairs of consecutive frames;
//   shape basis  for every identity q_j in the common pose (the template's), the H2 geodesic
//                q̄ -> q_j (geodesic(), vertex space, options.geodesic) and its initial velocity
//                (N-1)(q_1 - q_0); with shape_orthogonal_to_pose (default) each velocity is
//                first made G_q̄-orthogonal to the pose basis, so the whole basis [pose | shape]
//                is G_q̄-orthonormal: the latent metric at the template is the identity and
//                no shape direction duplicates a pose direction (which would make the
//                least-squares encode ill-posed). Off, it is the paper's two separate PCAs.
//
// n = min(pose_dims, numerical rank), m = min(shape_dims, numerical rank); a truncation is
// said on stderr and recorded in LatentModel::notes. The Gram matrices use the fp64 reference
// metric (pca_compute); the geodesics run on geodesic_compute (OpenCL fp32 by default).
// Deterministic for a seed. Progress lines "train: ..." on stderr.
#include <baresa/core/backend.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/metric_choice.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/synth/body_source.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

// Default cap on pose samples for V vertices: as many as fit 1.5 GiB of sample vectors, at
// most 2000 (the Gram matrix costs K² 3V multiply-adds and its eigen-decomposition grows as
// K³; measured on the loaded 2-core machine: K = 3000 on 13,380 vertices took 12 min).
int default_max_samples(Eigen::Index num_vertices);

struct TrainingOptions {
  int pose_dims = 130;
  int shape_dims = 40;
  int max_samples = 0;  // pose samples K (0: default_max_samples)
  std::uint64_t seed = 0;
  H2Parameters metric;  // stored in the model (unless choose_metric replaces it)
  // Choose the metric on the data first (metric_choice.hpp) and train the bases under the
  // chosen one; the measurement goes into the model's provenance ("metric_choice"). When the
  // data cannot validate a choice (fewer than 3 motions), `metric` is kept and that is said.
  // On by default, as `baresa train` without --params: the paper's weights put nearly all of a
  // body motion's energy in the a2 term, and their geodesics leave the motion (docs/models.md).
  // A caller that gives `metric` sets this to false.
  bool choose_metric = true;
  MetricChoiceOptions metric_choice;
  ComputeOptions pca_compute{Backend::Reference, Precision::Float64, ""};
  ComputeOptions geodesic_compute;  // OpenCL fp32 by default
  GeodesicOptions geodesic = [] {
    GeodesicOptions g;
    g.points = {3};
    g.lbfgs.max_iterations = 40;
    g.lbfgs.relative_gradient_tolerance = 1e-4;
    g.progress = false;
    return g;
  }();
  bool shape_orthogonal_to_pose = true;
  double rank_tolerance = 1e-9;
  bool progress = true;
  // Merged into the model's provenance (e.g. {"command": "...", "data": {...}}).
  std::string provenance_json = "{}";
};

struct TrainingReport {
  long long pose_pairs = 0;   // consecutive frame pairs available
  int pose_samples = 0;       // pairs used
  int pose_rank = 0, shape_rank = 0;
  int identities = 0;
  double pose_seconds = 0, shape_seconds = 0, geodesic_seconds = 0, total_seconds = 0;
  double shape_variance_in_pose_span = 0;  // fraction of the velocities' second moment projected out
  std::vector<double> geodesic_energies;   // per identity
  std::vector<double> straight_energies;   // per identity (straight path, same N)
  Eigen::MatrixXd shape_velocities;        // the geodesic velocities, (3V) x identities
  std::optional<MetricChoice> metric_choice;  // with choose_metric
};

// The option ranges train_latent_model refuses before any work, as an InputError "train: NAME
// must be ..., got V" (core/option_range.hpp): pose_dims and shape_dims 0..100000 (not both
// 0), max_samples 0..100000000 (0: as many as fit), geodesic.lbfgs.max_iterations 1..100000,
// each of geodesic.points 2..1000.
void check_training_options(const TrainingOptions& options);

// Sequences and identities in the template's connectivity. identities may be empty only when
// shape_dims == 0 (and sequences only when pose_dims == 0).
LatentModel train_latent_model(const Mesh& template_mesh, const SequenceSet& sequences,
                               const std::vector<Vertices>& identities, const TrainingOptions& options,
                               TrainingReport* report = nullptr);

LatentModel train_latent_model(const Mesh& template_mesh, const std::vector<std::vector<Vertices>>& sequences,
                               const std::vector<Vertices>& identities, const TrainingOptions& options,
                               TrainingReport* report = nullptr);

// The pose basis' samples: columns v = q_{t+1} - q_t ((3V) x K, flattened) of at most
// max_samples pairs of consecutive frames drawn uniformly without replacement
// (DeterministicRandom(seed)) from all sequences, each sequence read once. Fills report's
// pose_pairs and pose_samples. Throws InputError on frames of the wrong size or non-finite.
Eigen::MatrixXd frame_difference_samples(const SequenceSet& sequences, Eigen::Index num_vertices, int max_samples,
                                         std::uint64_t seed, bool verbose, TrainingReport* report = nullptr);

// The shape basis' samples: initial velocities (N-1)(q_1 - q_0) of the H2 geodesics
// q̄ -> identity (options.geodesic on options.geodesic_compute), (3V) x count columns. Fills
// report's identities, geodesic energies and geodesic_seconds.
Eigen::MatrixXd geodesic_velocities(const Mesh& template_mesh, const std::vector<Vertices>& identities,
                                    const TrainingOptions& options, TrainingReport* report = nullptr);

// Training data drawn in memory from a body model with the synth code (the recipe of the
// bench, the demo and the evaluation): `identities` shapes from DeterministicRandom(seed)
// perform the motions of `motions` (train | test | all | a,b,...) at `fps`; the shape basis
// uses `shape_identities` other shapes (0: max(identities, shape_dims)) drawn from
// DeterministicRandom(shape_seed), in the rest pose. The template is the body's rest mesh at
// shape 0 (on its output connectivity). random_motions > 0 adds that many random smooth
// motions of the pose sampler (synth/pose_sampler.hpp; MakeHuman-format bodies only),
// "random_s<motion_seed>_<i>" from motion_stream(motion_seed, i), performed by the same
// identities; motions "none" leaves only them.
struct BodyTrainingData {
  int identities = 24;
  std::uint64_t seed = 1;
  std::string motions = "train";
  int random_motions = 0;
  std::uint64_t motion_seed = 0;
  double fps = 60.0;
  int frames = 0;  // per motion (0: whole motions)
  int shape_identities = 0;
  std::uint64_t shape_seed = 2;
};

// What a body's training data asks for, checked before the body is built (its motion names
// depend on the body's folder, not on its mesh): at least one identity, random motions only on
// a MakeHuman-format body folder (the pose sampler works on its cmu_mb rig), motions that the
// body has (synth::BodySource::motion_selection), some motion at all. `body` is the body's
// spec ("mannequin" or a folder); and the ranges: identities 1..100000, random_motions
// 0..100000, fps > 0, frames 0..1000000 (0: whole motions), shape_identities 0..100000.
// Throws InputError; train_latent_model checks the same.
void check_body_training_data(const std::string& body, const BodyTrainingData& data);

LatentModel train_latent_model(const synth::BodySource& body, const BodyTrainingData& data,
                               const TrainingOptions& options, TrainingReport* report = nullptr);

// The template of a body: its rest mesh at shape 0 on the output connectivity.
Mesh body_template(const synth::BodySource& body);

}  // namespace baresa
