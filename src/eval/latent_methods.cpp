#include <baresa/cl/context.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/path_geodesic.hpp>

namespace baresa::eval {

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
                                      const EvalProtocol& protocol, const std::string& device,
                                      const std::string& name) {
  ComputeOptions c{Backend::OpenCL, Precision::Float64, device};
  if (!cl::Context::get(device).device().fp64) c.precision = Precision::Float32;
  auto metric = std::make_shared<const H2Metric>(model->faces(), model->num_vertices(),
                                                 model->metric(), c);
  GeodesicOptions go;
  go.lbfgs.max_iterations = protocol.geodesic_iterations;
  go.progress = false;
  go.precondition = false;  // the vertex preconditioner does not apply to latent codes
  go.label = "latent geodesic";
  SequenceMethod m;
  m.name = name;
  m.interpolate = [model, metric, go](const Mesh& a, const Mesh& b, int n) {
    GeodesicOptions o = go;
    o.steps = n > 3 ? std::vector<int>{3, n} : std::vector<int>{n};
    const GeodesicResult r =
        geodesic(metric, model->parametrization(), model->encode(a.V), model->encode(b.V), o);
    std::vector<Mesh> out;
    for (const auto& q : r.path) out.push_back(Mesh{q, model->faces()});
    return out;
  };
  return m;
}

}  // namespace baresa::eval
