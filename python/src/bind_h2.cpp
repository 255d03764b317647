// baresa.H2Metric: the split H2 metric and the discrete path energy (docs/theory.md §2-3).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/error.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <memory>
#include <mutex>

#include "arrays.hpp"

namespace baresa::python {
namespace {

// The Python H2Metric takes the connectivity per call (as meshes are (V, F) pairs) and keeps
// the C++ metric of the last one it saw, so repeated calls on one connectivity reuse the
// incidence tables and device buffers.
class PyH2Metric {
 public:
  PyH2Metric(const py::handle& params, const std::string& backend, const std::string& precision,
             const py::handle& device)
      : params_(to_h2_parameters(params)) {
    // As `baresa energy --backend/--precision`.
    const ComputeRequest request = compute_request(backend, precision, device_spec(device), "backend", "precision");
    py::gil_scoped_release release;  // as `baresa energy` decides
    compute_ = request.choose();
  }

  const H2Parameters& parameters() const { return params_; }
  std::string compute_text() const {
    return std::string(to_string(compute_.backend)) + " " + to_string(compute_.precision);
  }

  double inner(const py::handle& q, const py::handle& F, const py::handle& h, const py::handle& k) {
    auto [Q, H, K, faces] = tangent_args(q, F, h, k);
    return with_metric(faces, Q.rows(), [&](const H2Metric& g) { return g.inner(Q, H, K); });
  }

  py::dict terms(const py::handle& q, const py::handle& F, const py::handle& h, const py::handle& k) {
    auto [Q, H, K, faces] = tangent_args(q, F, h, k);
    return h2_terms_dict(
        with_metric(faces, Q.rows(), [&](const H2Metric& g) { return g.terms(Q, H, K); }));
  }

  py::array_t<double> flat(const py::handle& q, const py::handle& F, const py::handle& h) {
    auto [Q, H, K, faces] = tangent_args(q, F, h, h);
    return to_numpy(with_metric(faces, Q.rows(), [&](const H2Metric& g) { return g.flat(Q, H); }));
  }

  py::array_t<double> foot_point_gradient(const py::handle& q, const py::handle& F,
                                          const py::handle& h) {
    auto [Q, H, K, faces] = tangent_args(q, F, h, h);
    return to_numpy(
        with_metric(faces, Q.rows(), [&](const H2Metric& g) { return g.foot_point_gradient(Q, H); }));
  }

  py::object path_energy(const py::handle& path, const py::handle& F, bool gradient) {
    const Faces faces = to_faces(F, "F");
    const std::vector<Vertices> P = path_args(path, faces);
    std::vector<Vertices> g;
    const double E = with_metric(faces, P[0].rows(), [&](const H2Metric& m) {
      return m.path_energy(P, gradient ? &g : nullptr);
    });
    if (!gradient) return py::float_(E);
    return py::make_tuple(E, path_to_numpy(g));
  }

  py::dict path_terms(const py::handle& path, const py::handle& F) {
    const Faces faces = to_faces(F, "F");
    const std::vector<Vertices> P = path_args(path, faces);
    H2Terms t;
    with_metric(faces, P[0].rows(), [&](const H2Metric& m) { return m.path_energy(P, nullptr, &t); });
    return h2_terms_dict(t);
  }

 private:
  // Runs fn(metric) without the GIL, one call at a time, on the metric of this connectivity
  // (rebuilt when it differs from the last call's). The GIL is released before the lock is
  // taken, so a thread waiting for the lock never holds the GIL.
  template <class Fn>
  auto with_metric(const Faces& faces, Eigen::Index num_vertices, Fn&& fn)
      -> decltype(fn(std::declval<const H2Metric&>())) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!metric_ || metric_->num_vertices() != num_vertices || metric_->faces() != faces)
      metric_ = std::make_unique<H2Metric>(faces, num_vertices, params_, compute_);
    return fn(*metric_);
  }

  static void check_faces(const Faces& faces, Eigen::Index num_vertices) {
    validate(Mesh{Vertices::Zero(num_vertices, 3), faces}, "F");
  }

  std::tuple<Vertices, Vertices, Vertices, Faces> tangent_args(const py::handle& q, const py::handle& F,
                                                               const py::handle& h, const py::handle& k) {
    Vertices Q = to_vertices(q, "q"), H = to_vertices(h, "h"), K = to_vertices(k, "k");
    if (H.rows() != Q.rows() || K.rows() != Q.rows())
      throw InputError("h, k: expected arrays of the foot point's shape (" +
                       std::to_string(Q.rows()) + ", 3)");
    validate_vertices(Q, "q");
    validate_vertices(H, "h");
    validate_vertices(K, "k");
    Faces faces = to_faces(F, "F");
    check_faces(faces, Q.rows());
    return {std::move(Q), std::move(H), std::move(K), std::move(faces)};
  }

  static std::vector<Vertices> path_args(const py::handle& path, const Faces& faces) {
    std::vector<Vertices> P = to_path(path, "path");
    if (P.size() < 2) throw InputError("path: expected at least 2 points, got " + std::to_string(P.size()));
    for (size_t i = 0; i < P.size(); ++i) validate_vertices(P[i], "path[" + std::to_string(i) + "]");
    check_faces(faces, P[0].rows());
    return P;
  }

  H2Parameters params_;
  ComputeOptions compute_;
  std::unique_ptr<H2Metric> metric_;
  std::mutex mutex_;
};

}  // namespace

void bind_h2(py::module_& m) {
  py::class_<PyH2Metric>(
      m, "H2Metric",
      "The split H2 metric G_q(h, k) with weights params = (a0, a1, b1, c1, d1, a2) (a sequence,\n"
      "a dict or 'a0,a1,b1,c1,d1,a2'; default 1,1000,100,1,1,1) and the path energy\n"
      "E = (N-1) sum_i G_{m_i}(q_{i+1} - q_i, q_{i+1} - q_i) (docs/theory.md §2-3).\n\n"
      "backend: 'opencl' (OpenCL kernels, default) or 'reference' (plain C++ double precision).\n"
      "precision: 'auto' (fp64 where the device has it, as `baresa energy`), 'fp32', 'fp64'.\n"
      "The faces F are given per call; the metric of the last connectivity is kept.")
      .def(py::init<const py::handle&, const std::string&, const std::string&, const py::handle&>(),
           py::arg("params") = py::none(), py::arg("backend") = "opencl", py::arg("precision") = "auto",
           py::arg("device") = py::none())
      .def_property_readonly("params", [](const PyH2Metric& g) { return h2_parameters_dict(g.parameters()); })
      .def_property_readonly("compute", &PyH2Metric::compute_text, "e.g. 'opencl fp64'")
      .def("inner", &PyH2Metric::inner, py::arg("q"), py::arg("F"), py::arg("h"), py::arg("k"),
           "G_q(h, k) at the foot point (q, F) for tangent vectors h, k (n, 3).")
      .def("terms", &PyH2Metric::terms, py::arg("q"), py::arg("F"), py::arg("h"), py::arg("k"),
           "G_q(h, k) split into its six terms (dict a0..a2, each times its weight).")
      .def("flat", &PyH2Metric::flat, py::arg("q"), py::arg("F"), py::arg("h"),
           "G_q(h, .) as an (n, 3) array (= half the gradient of G_q(h, h) in h).")
      .def("foot_point_gradient", &PyH2Metric::foot_point_gradient, py::arg("q"), py::arg("F"),
           py::arg("h"), "d/dq G_q(h, h), h held fixed, (n, 3).")
      .def("path_energy", &PyH2Metric::path_energy, py::arg("path"), py::arg("F"),
           py::arg("gradient") = false,
           "E of a path (N, n, 3), N >= 2; with gradient=True returns (E, dE/dpath (N, n, 3)).")
      .def("path_terms", &PyH2Metric::path_terms, py::arg("path"), py::arg("F"),
           "The six terms of E (dict a0..a2, as `baresa energy --json` 'terms'; they sum to E).");
}

}  // namespace baresa::python
