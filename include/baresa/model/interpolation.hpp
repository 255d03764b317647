#pragma once
// Interpolation between two bodies in the latent space (the boundary value problem of
// docs/theory.md §5.4): a latent path α_0 … α_{K−1} minimising
//
//   E(F(α_·)) + λ D_σ(F(α_0), A) / <A,A>_σ + λ D_σ(F(α_{K−1}), B) / <B,B>_σ
//
// over all codes, started from the straight line between the ends' codes. An end given by a
// code alone is fixed (no data term); an end with a scan (in the model's frame, e.g.
// RegistrationResult::scan) is free with the data term.
//
// Frames in the scans' frame: each end may carry the alignment g that moved its scan onto the
// model (scan_to_model; identity for a code or a template mesh). The latent path is solved in
// the model's frame, where both registered bodies lie on the template, and frame k is placed
// by P(k/(K−1)), the screw motion from g_a⁻¹ to g_b⁻¹ (path_placement.hpp): frame 0 lies on
// scan A, frame K−1 on scan B, the frames between follow the rigid motion between them.
// interpolation_end(registration) builds a scan end from a registration. The linear model (the paper's
// Table 4) replaces E by the Euclidean length of the latent path: its minimiser is the straight
// line between the codes, which `linear` returns without optimising (energy still reported).
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/path_placement.hpp>
#include <baresa/model/registration.hpp>
#include <optional>
#include <string>

namespace baresa {

struct InterpolationEnd {
  Eigen::VectorXd code;      // retrieved or given
  std::optional<Mesh> scan;  // set: the end is free with a data term to this mesh (model frame)
  SimilarityTransform scan_to_model;  // g: the end's own frame onto the model's (identity: the model's)
};

// A scan end from its registration: the retrieved code, the scan as fitted (model frame) and
// its alignment, so that frame 0 (or K−1) lies on the scan as given.
InterpolationEnd interpolation_end(const RegistrationResult& registration);

struct InterpolationOptions {
  int points = 10;  // K >= 2
  bool linear = false;
  // The data terms of scan ends. 0 (the default): the model's calibrated data term, the last
  // stage of its registration schedule (registration.hpp): its σ, kernel and λ, so that an end
  // is held to its scan exactly as `register` holds the code it retrieved (a weaker λ lets the
  // ends drift towards each other, a shorter and cheaper path).
  double sigma = 0.0;   // metres
  double lambda = 0.0;  // weight of each normalised data term
  OrientationKernel kernel = OrientationKernel::Varifold;  // used with an explicit sigma
  int iterations = 100;
  double tolerance = 1e-5;  // relative gradient norm
  ComputeOptions varifold_compute;
  ComputeOptions h2_compute{Backend::OpenCL, Precision::Float64, ""};
  bool truncate = false;
  bool progress = true;
};

// The data term an interpolation uses (options resolved against the model's schedule).
struct InterpolationDataTerm {
  double sigma = 0.0, lambda = 0.0;
  OrientationKernel kernel = OrientationKernel::Varifold;
  bool calibrated = false;  // taken from the model's registration schedule
};
InterpolationDataTerm interpolation_data_term(const LatentModel& model, const InterpolationOptions& options);

struct InterpolationResult {
  PathCodes codes;              // K codes
  InterpolationDataTerm data_term;
  std::vector<Vertices> frames;  // decoded and placed in the scans' frame, template connectivity
  std::vector<Vertices> model_frames;  // decoded, the model's frame (frames before placement)
  std::vector<SimilarityTransform> placements;  // model frame -> scans' frame, one per frame
  double energy = 0.0;          // H2 path energy E of the result
  H2Terms terms;
  double straight_energy = 0.0;  // E of the straight line between the result's end codes
  double start_data = 0.0, end_data = 0.0;  // normalised data terms (0 at fixed ends)
  int iterations = 0;
  std::string stop_reason;  // "linear" for the linear model
  double seconds = 0.0;
};

// The option ranges interpolate refuses before any work, as an InputError "interpolation: NAME
// must be ..., got V" (core/option_range.hpp): points 2..1000, sigma and lambda >= 0 (0: the
// model's calibrated data term), iterations 1..100000, tolerance > 0.
void check_interpolation_options(const InterpolationOptions& options);

// Throws InputError for codes of the wrong size or options out of range.
InterpolationResult interpolate(const LatentModel& model, const InterpolationEnd& a,
                                const InterpolationEnd& b, const InterpolationOptions& options = {},
                                const LatentContext* context = nullptr);

}  // namespace baresa
