#pragma once
// Latent code retrieval of an unregistered scan T (docs/theory.md §5.3, the paper's Algorithm 1):
//
//   1. pre-alignment: T is moved onto the template q̄ by a rigid (or similarity) motion
//      minimising the kernel distance (match/rigid_alignment.hpp), T' = g T;
//   2. a latent path α_0 = 0 (the template, fixed), α_1 .. α_{N-1} free, minimising
//        E(F(α_0), …, F(α_{N-1})) + λ D_σ(F(α_{N-1}), T') / <T',T'>_σ
//      with L-BFGS through the stages of a Schedule (decreasing σ, increasing λ), each stage
//      starting from the path the last ended with; the code of T is α_{N-1};
//   3. (with alignment) the scan is re-aligned to the registered body F(α_{N-1}), which is
//      closer to it than the template, and the last stage is repeated.
//
// λ weighs the normalised data term, as in match() (schedule.hpp). The registered mesh
// F(α_{N-1}) lives in the model's frame; registered_in_scan_frame() maps it back onto T by
// g⁻¹. The scan may have any connectivity, resolution, noise and holes.
#include <baresa/core/mesh.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

enum class PreAlignment { None, Rigid, Similarity };
const char* to_string(PreAlignment a);
// "none" | "rigid" | "similarity"; throws UsageError otherwise.
PreAlignment pre_alignment_from_string(const std::string& name);

struct RegistrationOptions {
  Schedule schedule = load_latent_schedule(latent_schedule_names().front());
  int steps = 5;  // N of the last stage (earlier stages use min(stage.steps, N))
  PreAlignment alignment = PreAlignment::Rigid;
  RigidAlignmentOptions alignment_options;
  // After the schedule, re-align the scan to the registered body and repeat the last stage.
  bool refine_alignment = true;
  double refine_sigma = 0.025;  // metres
  int refine_iterations = 40;
  ComputeOptions varifold_compute;
  ComputeOptions h2_compute{Backend::OpenCL, Precision::Float64, ""};
  // Truncated varifold sums in the stages whose cutoff 4σ is below a quarter of the scan's
  // bounding-box diagonal (there they skip most pairs; at large σ they would not).
  bool truncate = true;
  bool progress = true;
  std::string label = "register";
};

struct RegistrationStage {
  int index = 0;
  ScheduleStage stage;
  double sigma = 0.0;  // metres
  int num_points = 0;
  double energy = 0.0;        // E at the end of the stage
  double data = 0.0;          // D_σ(F(α_{N-1}), T') / <T',T'>_σ
  double objective = 0.0;
  double gradient_norm = 0.0;
  int iterations = 0;
  int evaluations = 0;
  std::string stop_reason;
  double seconds = 0.0;
};

struct RegistrationResult {
  Eigen::VectorXd code;          // α_{N-1}, n + m entries
  PathCodes path;                // α_0 = 0, …, α_{N-1}
  std::vector<Vertices> vertices;  // F(α_i), model frame, template connectivity
  Faces faces;                   // the template's
  Mesh scan;                     // the scan as fitted, in the model frame (T' = g T)
  SimilarityTransform scan_to_model;  // g (identity without alignment)
  std::optional<RigidAlignmentResult> alignment;
  std::vector<RegistrationStage> stages;
  double energy = 0.0;  // E of the final path
  H2Terms terms;
  double alignment_seconds = 0.0;
  double seconds = 0.0;  // all of it
  std::string device;    // the path energy's device

  Mesh registered() const { return Mesh{vertices.back(), faces}; }
  Mesh registered_in_scan_frame() const {
    return Mesh{scan_to_model.inverse().apply(vertices.back()), faces};
  }
};

// Throws InputError for an invalid scan (no faces, non-finite, no area) or an empty
// schedule. `context` (from make_latent_context) is built when null.
RegistrationResult register_scan(const LatentModel& model, const Mesh& scan,
                                 const RegistrationOptions& options = {},
                                 const LatentContext* context = nullptr);

}  // namespace baresa
