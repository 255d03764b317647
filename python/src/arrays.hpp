#pragma once
// NumPy <-> baresa conversions for the Python module. Meshes are (V, F) pairs: V float64
// (n, 3), F integer (m, 3); paths are float64 (N, n, 3). Inputs of another float dtype or
// layout are converted (one copy); a wrong shape or dtype raises ValueError (InputError)
// naming the argument. Outputs hand their Eigen storage to NumPy without a copy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <string>
#include <utility>
#include <vector>

namespace baresa::python {

namespace py = pybind11;

Vertices to_vertices(const py::handle& array, const std::string& name);
Faces to_faces(const py::handle& array, const std::string& name);
// (N, n, 3) -> N vertex arrays.
std::vector<Vertices> to_path(const py::handle& array, const std::string& name);
// A 1-D float64 array of any length.
Eigen::VectorXd to_vector(const py::handle& array, const std::string& name);
// (V, F) validated as a mesh (finite, in-range indices, at least one face).
Mesh to_mesh(const py::handle& V, const py::handle& F, const std::string& name);

// Zero-copy: the array owns the moved matrix through a capsule.
py::array_t<double> to_numpy(Vertices&& V);
py::array_t<int> to_numpy(Faces&& F);
py::array_t<double> to_numpy(Eigen::VectorXd&& v);
// (N, n, 3), one copy.
py::array_t<double> path_to_numpy(const std::vector<Vertices>& path);

// H2 parameters from a sequence of six numbers, a dict {"a0": .., ...} (missing keys keep
// their defaults) or a string "a0,a1,b1,c1,d1,a2"; None gives the defaults.
H2Parameters to_h2_parameters(const py::handle& params);
py::dict h2_parameters_dict(const H2Parameters& p);
py::dict h2_terms_dict(const H2Terms& t);

// device=None -> "" (BARESA_DEVICE or the default rule); an int -> its index; a str as is.
std::string device_spec(const py::handle& device);

// Turns baresa's progress lines off for the duration of a call when quiet is set.
class QuietScope {
 public:
  explicit QuietScope(bool quiet);
  ~QuietScope();
  QuietScope(const QuietScope&) = delete;
  QuietScope& operator=(const QuietScope&) = delete;

 private:
  bool quiet_;
  bool previous_;
};

// Bindings, one file per component.
void bind_core(py::module_& m);
void bind_varifold(py::module_& m);
void bind_h2(py::module_& m);
void bind_match(py::module_& m);
void bind_model(py::module_& m);
void bind_latent(py::module_& m);  // after bind_model: adds methods to LatentModel
void bind_synth(py::module_& m);

}  // namespace baresa::python
