#include <baresa/eval/latent_methods.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>

namespace baresa::eval {

RegistrationMethod latent_registration_method(std::shared_ptr<const LatentModel> model,
                                              std::shared_ptr<const LatentContext> context,
                                              const EvalProtocol& protocol,
                                              const std::string& device,
                                              const std::string& name) {
  RegistrationOptions o;
  o.schedule = load_latent_schedule(protocol.latent_schedule);
  if (protocol.match_iterations > 0)
    for (auto& st : o.schedule.stages) st.iterations = protocol.match_iterations;
  o.progress = false;
  o.varifold_compute.device = device;
  o.h2_compute.device = device;
  return {name, [model, context, o](const Mesh& scan) {
            return register_scan(*model, scan, o, context.get()).registered_in_scan_frame();
          }};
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
        interpolate(*model, {model->encode(a.V), std::nullopt}, {model->encode(b.V), std::nullopt},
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
  return m;
}

}  // namespace baresa::eval
