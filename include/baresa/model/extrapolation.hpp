#pragma once
// extrapolate's path (`baresa extrapolate`): from two consecutive frames A and B, each a code,
// a template mesh or a scan (latent_input.hpp; a scan is registered here and its alignment
// places the frames back on it, placed_shot_frames), the linear model's line or the geodesic
// shot (latent_shooting.hpp) on the device's fp64 metric (shooting_compute).
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace baresa {

struct Extrapolation {
  PathCodes codes;                         // K + 1, fewer when a step failed (keep_partial)
  std::optional<ShootingFailure> failure;  // the step that ended the path
  PlacedFrames placed;                     // the frames in the inputs' frame
  double a_seconds = 0.0, b_seconds = 0.0;  // the registrations of scan inputs (0: none)
  nlohmann::json report;                    // shooting_report_json's
};

// The option ranges extrapolate refuses before any work: the shot's (check_shooting_options,
// K = steps, also for the linear model's line) and the registration's of scan inputs
// (check_registration_options).
void check_extrapolation_options(int steps, const ShootingOptions& shooting, const RegistrationOptions& registration);

// `a` and `b` are registered in place when they are scans (labels "register A", "register B");
// `linear`: the linear model's line a + k (b - a), no metric.
Extrapolation extrapolate(const LatentModel& model, LatentInput& a, LatentInput& b, int steps, bool linear,
                          const ShootingOptions& shooting, const RegistrationOptions& registration,
                          const std::string& device);

}  // namespace baresa
