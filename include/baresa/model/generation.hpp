#pragma once
// Random bodies (docs/theory.md §5.7, paper §4.7): Gaussian mixtures fitted to initial latent
// velocities of retrieval results, one pose and one shape draw per body, each shot from the
// template α_0 = 0 for one unit of time in K steps (match/shooting.hpp); the body is α_K.
//
// The velocity of a retrieved code β is that of the K-segment discrete geodesic from the
// template to β: the boundary value problem α_0 = 0, α_K = β (model/interpolation.hpp, ends
// fixed) gives α_1, and v = K (α_1 - α_0). A body is shot from the same discretisation,
// α_0 = 0 and α_1 = v / K, so a velocity of the data is shot back onto its own code (a shot
// path is the critical point of that problem) and a draw near it onto a body near it.
// Why not the straight-line velocity v = β: the geodesic started along the straight line is
// not the one to β; on a 130 + 40 MakeHuman model its metric stiffens by 40 % per fine step
// within two of four steps and no sub-step count up to 64 converges, while the geodesic's own
// velocity (here |v| 48 against |β| 75, 37° apart) is shot in 1 sub-step per step onto β
// (0.02 mm). Nor the Legendre start of shoot_velocity: it is second-order accurate for the
// continuous geodesic, whose end differs from the discrete one's by 220-340 mm on such a code.
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/model/gaussian_mixture.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <nlohmann/json_fwd.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

// The retrieved codes generation is fitted to.
struct GenerationCodes {
  std::vector<Eigen::VectorXd> codes;  // one per retrieval result, n + m entries
  int from_path_codes = 0;  // the last row of a result.json "path_codes" (the retrieval path)
  int from_codes = 0;       // code.npy, or a row of a codes .npy
};

// `path`: a folder of retrieval results (`register` sub-folders with code.npy and
// result.json), one such folder, or a (k, n+m) .npy of codes. Throws InputError naming the
// file (a path_codes row of the wrong size or holding a non-number, no results).
GenerationCodes read_generation_codes(const std::string& path, const LatentModel& model);

// v = K (α_1 - α_0) of the K-segment discrete geodesic template -> code (see above); the
// boundary value problem runs on `compute` (fp64), at most `iterations` L-BFGS iterations, in
// `context` (make_latent_context(model, compute); made here when null).
struct GeodesicVelocity {
  Eigen::VectorXd velocity;
  int iterations = 0;
  double energy = 0.0, straight_energy = 0.0;
};
GeodesicVelocity geodesic_velocity(const LatentModel& model, const Eigen::VectorXd& code, int K,
                                   const ComputeOptions& compute, int iterations = 1000,
                                   const LatentContext* context = nullptr);

struct GenerationOptions {
  int count = 8;               // bodies
  std::uint64_t seed = 1;      // the same seed gives the same bodies bit for bit
  int steps = 4;               // K shooting steps over the unit time (the paper's N = 5)
  int pose_components = 10;    // mixture components (fewer when there are fewer samples)
  int shape_components = 6;
  int geodesic_iterations = 1000;  // L-BFGS cap of each velocity's boundary value problem
  ComputeOptions compute;      // the geodesics' and the shooting's (fp64 on OpenCL, else the C++ reference)
  ShootingOptions shooting;    // per-body shooting (label, progress and hints are set here)
  bool progress = true;
  // The caller's names of `steps` and `seed` ("--steps" and "--seed" on the CLI): a body too
  // far to shoot asks for more of the one or another of the other.
  std::string steps_option = "steps", seed_option = "seed";
};

struct GeneratedBody {
  Eigen::VectorXd velocity;  // the draw, n + m
  Eigen::VectorXd code;      // α_K
  ShootingResult shot;
  double max_relative_residual = 0.0;  // largest |Φ|/s over the steps
  double seconds = 0.0;
};

struct GenerationResult {
  std::vector<GeodesicVelocity> data;  // the velocity of each code fitted to
  double geodesic_seconds = 0.0;
  std::optional<GaussianMixtureFit> pose_fit, shape_fit;  // absent for a part of zero dims
  std::vector<GeneratedBody> bodies;
  int samples = 0;          // velocities the mixtures were fitted to
  std::string device;       // what shot the bodies
  ComputeOptions compute;
  double seconds = 0.0;
};

// The option ranges generate_bodies refuses before any work, as an InputError "generate: NAME
// must be ..., got V" (core/option_range.hpp): count 1..100000, steps 1..999
// (steps + 1 interpolation points), pose_components and shape_components >= 1,
// geodesic_iterations 1..100000.
void check_generation_options(const GenerationOptions& options);

// The velocity of every code (geodesic_velocity), then the mixtures fitted to them (pose and
// shape parts separately, seeds seed and seed + 1), options.count draws (per body one pose
// draw, then one shape draw, from one stream seeded seed ^ 0x9e3779b97f4a7c15), each shot
// from α_0 = 0, α_1 = v / K. Throws InputError for bad options, no codes, or a body the model
// cannot shoot (too far, degenerate: the draw's fault; the message names the body and asks for
// more steps or another seed), ShootingError for a numerical failure.
GenerationResult generate_bodies(const LatentModel& model, const std::vector<Eigen::VectorXd>& codes,
                                 const GenerationOptions& options);

// generate's result.json without what only the caller knows (model and input paths, files,
// whole-command seconds): fit {samples, codes_from_path_codes, codes_from_codes,
// velocity_definition, geodesic_iterations [...], geodesic_seconds, pose {...}, shape {...}},
// seed, count, steps, model_fingerprint, device, backend, precision, samples [{index,
// max_relative_residual, seconds, substeps, velocity_norm}], generation_seconds.
nlohmann::json generation_report_json(const LatentModel& model, const GenerationResult& result,
                                      const GenerationCodes& input, const GenerationOptions& options);

}  // namespace baresa
