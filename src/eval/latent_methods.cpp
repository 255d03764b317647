#include <baresa/core/error.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/model_floor.hpp>
#include <chrono>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/path_placement.hpp>
#include <baresa/model/registration.hpp>

namespace baresa::eval {

namespace {

// register_scan's verdict on its own result.
RegistrationSelfCheck self_check(const baresa::RegistrationResult& r) {
  RegistrationSelfCheck c;
  c.unexplained = r.unexplained.fraction;
  c.warnings = r.warnings;
  c.retried = r.retry.has_value();
  c.retry_taken = r.retry && r.retry->taken;
  return c;
}

// What `register` runs (default_registration_options: the model's own schedule, search and
// prior), or the protocol's named schedule.
RegistrationOptions eval_registration_options(const LatentModel& model, const EvalProtocol& protocol,
                                              const std::string& device) {
  RegistrationOptions o = default_registration_options(model);
  if (!protocol.latent_schedule.empty()) o.schedule = load_latent_schedule(protocol.latent_schedule);
  if (protocol.match_iterations > 0)
    for (auto& st : o.schedule.stages) st.iterations = protocol.match_iterations;
  o.progress = false;
  o.varifold_compute.device = device;
  o.h2_compute.device = device;
  return o;
}

// Decoded latent frames placed in the scans' frame. The latent path carries no rigid motion;
// frame k is placed by the similarity motion through the two ends' placements P_a = g_a^-1,
// P_b = g_b^-1 (model/path_placement.hpp): P(k / (K-1)) between them for an interpolation,
// the constant screw P(k) for an extrapolation, as `interpolate` and `extrapolate` place theirs.
std::vector<Mesh> in_scans_frame(const LatentModel& model, const std::vector<Vertices>& frames,
                                 const ScanRegistration& a, const ScanRegistration& b, bool extrapolate) {
  const SimilarityTransform pa = a.scan_to_model.inverse(), pb = b.scan_to_model.inverse();
  const int count = static_cast<int>(frames.size());
  const std::vector<SimilarityTransform> placements =
      extrapolate ? extrapolated_placements(pa, pb, count - 1) : interpolated_placements(pa, pb, count);
  std::vector<Mesh> out;
  for (auto& q : place_frames(frames, placements)) out.push_back(Mesh{std::move(q), model.faces()});
  return out;
}

}  // namespace

RegistrationMethod latent_registration_method(std::shared_ptr<const LatentModel> model,
                                              std::shared_ptr<const LatentContext> context,
                                              const EvalProtocol& protocol,
                                              const std::string& device,
                                              const std::string& name) {
  RegistrationOptions o = eval_registration_options(*model, protocol, device);
  o.refine = true;  // one registration gives both rows: the latent fit and its refinement
  return {{name + " latent fit", name + " + refinement"},
          [model, context, o](const EvalScan& scan) {
            const baresa::RegistrationResult r = register_scan(*model, scan.scan, o, context.get());
            const double refine = r.refinement ? r.refinement->seconds : 0.0;
            std::vector<RegistrationOutput> out = {{r.registered_in_scan_frame(), r.seconds - refine, self_check(r)}};
            if (!r.refinement) throw Error("the registration returned no refinement");
            out.push_back({r.refined_in_scan_frame(), r.seconds, self_check(r)});
            return out;
          }};
}

RegistrationMethod floor_method(std::shared_ptr<const LatentModel> model, const std::string& name) {
  return {{name}, [model](const EvalScan& scan) {
            const auto t0 = std::chrono::steady_clock::now();
            const ModelFloor f = model_floor(*model, scan.truth.V);
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            return std::vector<RegistrationOutput>{{Mesh{f.in_truth_frame, model->faces()}, s, std::nullopt}};
          }};
}

ScanRegistrar latent_scan_registrar(std::shared_ptr<const LatentModel> model,
                                    std::shared_ptr<const LatentContext> context,
                                    const EvalProtocol& protocol, const std::string& device) {
  const RegistrationOptions o = eval_registration_options(*model, protocol, device);
  return [model, context, o](const Mesh& scan) {
    const baresa::RegistrationResult r = register_scan(*model, scan, o, context.get());
    return ScanRegistration{r.code, r.scan_to_model, r.scan, r.seconds, self_check(r)};
  };
}

SequenceMethod latent_linear_method(std::shared_ptr<const LatentModel> model,
                                    const std::string& name) {
  SequenceMethod m;
  m.name = name;
  auto path = [model](const Mesh& a, const Mesh& b, int n, bool extrapolate) {
    const Eigen::VectorXd xa = model->encode(a.V), xb = model->encode(b.V);
    std::vector<Mesh> out;
    for (int k = 0; k < n; ++k) {
      const double t = extrapolate ? k : static_cast<double>(k) / (n - 1);
      out.push_back(model->decode_mesh(xa + t * (xb - xa)));
    }
    return out;
  };
  m.interpolate = [path](const Mesh& a, const Mesh& b, int n) { return path(a, b, n, false); };
  m.extrapolate = [path](const Mesh& a, const Mesh& b, int n) { return path(a, b, n, true); };
  auto scan_path = [model](const ScanRegistration& a, const ScanRegistration& b, int n, bool extrapolate) {
    std::vector<Vertices> frames;
    for (int k = 0; k < n; ++k) {
      const double t = extrapolate ? k : static_cast<double>(k) / (n - 1);
      frames.push_back(model->decode(a.code + t * (b.code - a.code)));
    }
    return in_scans_frame(*model, frames, a, b, extrapolate);
  };
  m.interpolate_scans = [scan_path](const ScanRegistration& a, const ScanRegistration& b, int n) {
    return scan_path(a, b, n, false);
  };
  m.extrapolate_scans = [scan_path](const ScanRegistration& a, const ScanRegistration& b, int n) {
    return scan_path(a, b, n, true);
  };
  return m;
}

SequenceMethod latent_geodesic_method(std::shared_ptr<const LatentModel> model,
                                      std::shared_ptr<const LatentContext> context,
                                      const EvalProtocol& protocol, const std::string& device,
                                      const std::string& name) {
  InterpolationOptions o;
  o.iterations = protocol.geodesic_iterations;
  o.progress = false;
  o.varifold_compute.device = device;
  o.h2_compute.device = device;
  SequenceMethod m;
  m.name = name;
  m.interpolate = [model, context, o](const Mesh& a, const Mesh& b, int n) {
    InterpolationOptions io = o;
    io.points = n;
    const InterpolationResult r =
        interpolate(*model, {model->encode(a.V), std::nullopt, {}}, {model->encode(b.V), std::nullopt, {}},
                    io, context.get());
    std::vector<Mesh> out;
    for (const auto& q : r.frames) out.push_back(Mesh{q, model->faces()});
    return out;
  };
  // Extrapolation: discrete geodesic shooting from the codes of the first two frames.
  auto metric = latent_metric(*model, ComputeOptions{Backend::OpenCL, Precision::Float64, device});
  ShootingOptions so;
  so.progress = false;
  so.substeps_option = so.tolerance_option = "";  // eval sets neither: its hints name none
  m.extrapolate = [model, metric, so](const Mesh& a, const Mesh& b, int n) {
    const ShootingResult r = shoot(*model, model->encode(a.V), model->encode(b.V), n - 1, so, metric);
    std::vector<Mesh> out;
    for (const auto& x : r.codes) out.push_back(model->decode_mesh(x));
    return out;
  };
  // From scans: the retrieved codes; interpolation holds the ends to their scans (in the model
  // frame) by the calibrated data term, as `interpolate` does with two scans.
  m.interpolate_scans = [model, context, o](const ScanRegistration& a, const ScanRegistration& b, int n) {
    InterpolationOptions io = o;
    io.points = n;
    const InterpolationResult r = interpolate(*model, {a.code, a.scan_in_model_frame, {}},
                                              {b.code, b.scan_in_model_frame, {}}, io, context.get());
    return in_scans_frame(*model, r.frames, a, b, false);
  };
  m.extrapolate_scans = [model, metric, so](const ScanRegistration& a, const ScanRegistration& b, int n) {
    const ShootingResult r = shoot(*model, a.code, b.code, n - 1, so, metric);
    std::vector<Vertices> frames;
    for (const auto& x : r.codes) frames.push_back(model->decode(x));
    return in_scans_frame(*model, frames, a, b, true);
  };
  return m;
}

}  // namespace baresa::eval
