#include <baresa/model/extrapolation.hpp>

#include <baresa/core/progress.hpp>
#include <baresa/model/latent_reports.hpp>

namespace baresa {

namespace {

// Registers a scan input and returns its seconds (0 for every other input).
double register_input(LatentInput& in, const LatentModel& model, RegistrationOptions ro, const char* label) {
  if (!in.scan) return 0.0;
  ro.label = label;
  const RegistrationResult r = register_scan(model, *in.scan, ro);
  set_registration(in, r);
  return r.seconds;
}

}  // namespace

void check_extrapolation_options(int steps, const ShootingOptions& shooting, const RegistrationOptions& registration) {
  check_shooting_options(shooting, steps);
  check_registration_options(registration);
}

Extrapolation extrapolate(const LatentModel& model, LatentInput& a, LatentInput& b, int steps, bool linear,
                          const ShootingOptions& so, const RegistrationOptions& ro, const std::string& device) {
  check_extrapolation_options(steps, so, ro);
  Extrapolation x;
  x.a_seconds = register_input(a, model, ro, "register A");
  x.b_seconds = register_input(b, model, ro, "register B");
  if (linear) {
    x.codes = linear_extrapolation(a.code, b.code, steps);
    x.placed = placed_shot_frames(model, x.codes, a.scan_to_model, b.scan_to_model);
    x.report = shooting_report_json(model, steps, nullptr, so, nullptr, {}, &x.placed.placements);
    return x;
  }
  const ComputeOptions compute = shooting_compute(device);
  const auto metric = latent_metric(model, compute);
  if (so.progress)
    progress("extrapolate: " + std::to_string(steps) + " steps in a " + std::to_string(model.code_size()) +
             "-dimensional latent space on " + metric->device_description());
  const ShootingResult r = shoot(model, a.code, b.code, steps, so, metric);
  x.codes = r.codes;
  x.failure = r.failure;
  x.placed = placed_shot_frames(model, x.codes, a.scan_to_model, b.scan_to_model);
  x.report = shooting_report_json(model, steps, &r, so, metric.get(), compute, &x.placed.placements);
  return x;
}

}  // namespace baresa
