// baresa.VarifoldKernel: the kernel varifold / current distance (docs/theory.md §4) and its gradient.
#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>
#include <cmath>
#include <memory>
#include <mutex>

#include "arrays.hpp"

namespace baresa::python {
namespace {

// A target prepared once: <T,T> and its device buffers are kept between calls.
struct PreparedTarget {
  std::shared_ptr<const VarifoldKernel::Target> target;
  VarifoldOptions options;  // of the kernel that prepared it
};

class PyVarifoldKernel {
 public:
  PyVarifoldKernel(double sigma, const std::string& kernel, const std::string& sum_method,
                   const std::string& backend, const py::handle& device, const std::string& precision,
                   double radius) {
    VarifoldOptions o;
    o.sigma = sigma;
    o.kernel = orientation_kernel_from_string(kernel);
    // The names and rules of `baresa distance --sum-method/--backend/--radius`.
    o.sum_method = sum_method_from_string(sum_method);
    o.compute.backend = backend_from_string(backend, "backend");
    o.compute.precision = precision_from_string(precision, "precision");
    o.truncation_radius = radius;  // its range: check_varifold_options (VarifoldKernel)
    if (radius > 0) o.sum_method = truncated_sum_method(o.sum_method);
    o.compute.device = device_spec(device);
    py::gil_scoped_release release;
    kernel_ = std::make_unique<VarifoldKernel>(o);
  }

  const VarifoldOptions& options() const { return kernel_->options(); }
  std::string device_name() const { return kernel_->device_name(); }

  double inner(const py::handle& V, const py::handle& F, const py::handle& VT,
               const py::handle& FT) {
    const Mesh S = to_mesh(V, F, "source"), T = to_mesh(VT, FT, "target");
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return kernel_->inner(S, T);
  }

  py::dict breakdown(const py::handle& V, const py::handle& F, const py::handle& VT,
                     const py::handle& FT) {
    const Mesh S = to_mesh(V, F, "source"), T = to_mesh(VT, FT, "target");
    VarifoldBreakdown b;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      b = kernel_->breakdown(S, T);
    }
    py::dict d;
    d["aa"] = b.ss;
    d["ab"] = b.st;
    d["bb"] = b.tt;
    d["distance"] = b.distance();
    d["sqrt_distance"] = std::sqrt(std::max(b.distance(), 0.0));
    return d;
  }

  PreparedTarget prepare(const py::handle& VT, const py::handle& FT) {
    const Mesh T = to_mesh(VT, FT, "target");
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return PreparedTarget{kernel_->prepare_target(T), kernel_->options()};
  }

  py::object distance_to(const Mesh& S, const VarifoldKernel::Target& T, bool gradient) {
    Vertices g;
    double d;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      d = kernel_->distance(S, T, gradient ? &g : nullptr);
    }
    if (!gradient) return py::float_(d);
    return py::make_tuple(d, to_numpy(std::move(g)));
  }

  py::object distance(const py::handle& V, const py::handle& F, const py::handle& VT,
                      const py::handle& FT, bool gradient) {
    const Mesh S = to_mesh(V, F, "source"), T = to_mesh(VT, FT, "target");
    if (!gradient) {
      double d;
      {
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(mutex_);
        d = kernel_->distance(S, T);
      }
      return py::float_(d);
    }
    std::shared_ptr<const VarifoldKernel::Target> t;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      t = kernel_->prepare_target(T);
    }
    return distance_to(S, *t, true);
  }

  py::object distance_prepared(const py::handle& V, const py::handle& F,
                               const PreparedTarget& target, bool gradient) {
    const Mesh S = to_mesh(V, F, "source");
    return distance_to(S, *target.target, gradient);
  }

 private:
  std::unique_ptr<VarifoldKernel> kernel_;
  std::mutex mutex_;  // one call at a time per kernel (device buffers are per object)
};

}  // namespace

void bind_varifold(py::module_& m) {
  py::class_<PreparedTarget>(m, "VarifoldTarget",
                             "A target prepared by VarifoldKernel.prepare: <T,T> and its device\n"
                             "buffers are computed once. Use it with the kernel that made it.")
      .def_property_readonly("self_inner", [](const PreparedTarget& t) { return t.target->self_inner(); },
                             "<T,T>")
      .def_property_readonly("num_faces", [](const PreparedTarget& t) { return t.target->num_faces(); });

  py::class_<PyVarifoldKernel>(
      m, "VarifoldKernel",
      "Kernel varifold or current distance (docs/theory.md §4):\n"
      "  <S,T> = sum_ij a_i a_j exp(-|c_i - c_j|^2 / sigma^2) k(n_i, n_j),\n"
      "  D(S,T) = <S,S> - 2 <S,T> + <T,T>,  k = (n.n')^2 (varifold) or n.n' (current).\n\n"
      "sigma: kernel width in metres. kernel: 'varifold' or 'current'.\n"
      "sum_method: how the double sums run, as `baresa distance --sum-method`: 'auto' (default:\n"
      "        chosen from sigma and the target), 'dense' (every pair), 'truncated' (face pairs\n"
      "        beyond radius*sigma skipped), 'clustered', 'clustered+truncated', 'grid'.\n"
      "backend: 'opencl' (default) or 'reference' (plain C++ double precision, slow), as the\n"
      "        CLI's --backend. precision: 'fp32' (default) or 'fp64' OpenCL kernels.\n"
      "device: None (BARESA_DEVICE or the first GPU, else CPU), an index or a name substring.\n"
      "radius: truncation radius in units of sigma (0: 4.01); > 0 truncates, as --radius.")
      .def(py::init<double, const std::string&, const std::string&, const std::string&, const py::handle&,
                    const std::string&, double>(),
           py::arg("sigma"), py::arg("kernel") = "varifold", py::arg("sum_method") = "auto",
           py::arg("backend") = "opencl", py::arg("device") = py::none(), py::arg("precision") = "fp32",
           py::arg("radius") = 0.0)
      .def_property_readonly("sigma", [](const PyVarifoldKernel& k) { return k.options().sigma; })
      .def_property_readonly("kernel", [](const PyVarifoldKernel& k) { return std::string(to_string(k.options().kernel)); })
      .def_property_readonly("sum_method", [](const PyVarifoldKernel& k) { return std::string(to_string(k.options().sum_method)); },
                             "the sum method asked for ('auto' until a target resolves it)")
      .def_property_readonly("backend", [](const PyVarifoldKernel& k) { return std::string(to_string(k.options().compute.backend)); })
      .def_property_readonly("device", &PyVarifoldKernel::device_name, "the device the sums run on")
      .def("inner", &PyVarifoldKernel::inner, py::arg("V"), py::arg("F"), py::arg("VT"), py::arg("FT"),
           "<S,T> for S = (V, F), T = (VT, FT).")
      .def("breakdown", &PyVarifoldKernel::breakdown, py::arg("V"), py::arg("F"), py::arg("VT"),
           py::arg("FT"),
           "dict with the keys of `baresa distance --json`: aa, ab, bb, distance, sqrt_distance.")
      .def("prepare", &PyVarifoldKernel::prepare, py::arg("VT"), py::arg("FT"),
           "A prepared target (VarifoldTarget) for repeated distances to one mesh.")
      .def("distance", &PyVarifoldKernel::distance_prepared, py::arg("V"), py::arg("F"),
           py::arg("target"), py::arg("gradient") = false,
           "D(S, T) to a prepared target; with gradient=True returns (D, dD/dV), dD/dV (n, 3).")
      .def("distance", &PyVarifoldKernel::distance, py::arg("V"), py::arg("F"), py::arg("VT"),
           py::arg("FT"), py::arg("gradient") = false,
           "D(S, T) for S = (V, F), T = (VT, FT); with gradient=True returns (D, dD/dV).");
}

}  // namespace baresa::python
