#pragma once
// The reports of the latent problems, built once here so that the command-line tool (its
// result.json files and --json output) and the Python module (its info dicts) say the same
// thing under the same keys. Each returns a JSON object (a value, built once here; the files
// and --json hold its dump(2), Python converts it to a dict; <nlohmann/json.hpp> to read one);
// the CLI adds what only it knows (input and model paths, "files" it wrote, whole-command seconds),
// Python adds NumPy arrays. Lengths are in metres ("units": "metres").
//
//   registration: model_fingerprint, units, code, pose_dims, shape_dims, schedule, align, N,
//                 energy, terms {a0..a2}, varifold, sqrt_varifold, varifold_sigma, chamfer,
//                 chamfer_squared, chamfer_samples, mean_distance_to_scan, stages [...],
//                 alignment {...} | null, device, backend, precision, seconds
//   interpolation: model_fingerprint, units, points, linear, sigma, lambda, max_iterations,
//                 energy, terms, straight_energy, frame, placements [...], data_start, data_end,
//                 iterations, stop, device, backend, precision, interpolation_seconds
//   shooting:     model_fingerprint, method ("bare-esa" | "linear"), steps (K), frames (K + 1;
//                 fewer when a step failed), frame and placements [...] (given placements),
//                 converged, failure {step, kind, input_fault, message, residual} | null, and
//                 for bare-esa jacobian, tolerance, max_iterations, shooting [...] (one entry per
//                 step), seconds_per_step; device, backend, precision (null for linear)
//   placements:   one {rotation (3 x 3), translation, scale} per frame, x -> scale R x + t from
//                 the model's frame to the inputs' (path_placement.hpp); frame: "inputs" when any
//                 is not the identity, else "model"
//   transfer:     model_fingerprint, frames, target_shape_code
//   training:     model_fingerprint, units, pose_dims, shape_dims, vertices, pose_samples,
//                 pose_pairs_available, pose_rank, shape_identities, shape_rank, pose_explained,
//                 shape_explained, shape_variance_in_pose_span, notes, pose_seconds,
//                 shape_seconds, geodesic_seconds, device, backend, precision
//   model info:   model, vertices, faces, pose_dims, shape_dims, code_size, units, fingerprint,
//                 metric, pose_explained_variance, shape_explained_variance, pose_explained,
//                 shape_explained, notes, provenance
#include <baresa/core/mesh.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace baresa {

// Fit metrics of the registered mesh (scan frame) against `scan` (model/fit_metrics.hpp).
nlohmann::json registration_report_json(const LatentModel& model, const RegistrationResult& result,
                                        const RegistrationOptions& options, const LatentContext& context,
                                        const Mesh& scan);

nlohmann::json interpolation_report_json(const LatentModel& model, const InterpolationResult& result,
                                         const InterpolationOptions& options, const LatentContext& context);

// `result` is null for the linear model; `metric` is the shooting metric (null for linear);
// `placements` the frames' placements (placed_shot_frames), null: not reported.
nlohmann::json shooting_report_json(const LatentModel& model, int steps, const ShootingResult* result,
                                    const ShootingOptions& options, const H2Metric* metric,
                                    const ComputeOptions& compute,
                                    const std::vector<SimilarityTransform>* placements = nullptr);

// "inputs" when a placement is not the identity (frames moved onto the inputs), else "model".
std::string frame_label(const std::vector<SimilarityTransform>& placements);

nlohmann::json transfer_report_json(const LatentModel& model, const PathCodes& codes,
                                    const Eigen::VectorXd& target_code);

nlohmann::json training_report_json(const LatentModel& model, const TrainingReport& report,
                                    const TrainingOptions& options);

// `baresa model info --json` of the model folder `path`: its provenance as an object (the text
// as stored when it is not JSON).
nlohmann::json model_info_json(const LatentModel& model, const std::string& path);

// The compute a latent geodesic shooting runs on: fp64 on the OpenCL device, else the C++
// double reference (Newton with finite differences needs doubles; cl/compute_choice.hpp).
ComputeOptions shooting_compute(const std::string& device);

}  // namespace baresa
