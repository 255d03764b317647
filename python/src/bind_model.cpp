// baresa.LatentModel: the BaRe-ESA latent model q = q̄ + B α (docs/theory.md §5.1), folder load/save,
// decode and encode.
#include <baresa/core/error.hpp>
#include <baresa/model/latent_model.hpp>
#include <cstring>

#include "arrays.hpp"

namespace baresa::python {
namespace {

// (k, V, 3) float array -> (3 V) x k columns (entry 3i+c of column j is basis[j, i, c]).
Eigen::MatrixXd basis_from_numpy(const py::handle& h, Eigen::Index num_vertices, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 3 || a.shape(2) != 3 || a.shape(1) != num_vertices)
    throw InputError(name + ": expected a float (k, " + std::to_string(num_vertices) +
                     ", 3) array (k basis vectors of the template's vertices)");
  Eigen::MatrixXd B(3 * num_vertices, a.shape(0));
  // Column-major B holds column j contiguously: exactly basis[j] in C order.
  if (B.size() > 0) std::memcpy(B.data(), a.data(), sizeof(double) * B.size());
  return B;
}

py::array_t<double> basis_to_numpy(const Eigen::MatrixXd& B) {
  const py::ssize_t k = B.cols(), n = B.rows() / 3;
  py::array_t<double> a({k, n, py::ssize_t(3)});
  if (B.size() > 0) std::memcpy(a.mutable_data(), B.data(), sizeof(double) * B.size());
  return a;
}

LatentModel make_model(const py::handle& V, const py::handle& F, const py::handle& pose,
                       const py::handle& shape, const py::handle& params) {
  Mesh t = to_mesh(V, F, "template");
  const Eigen::Index n = t.V.rows();
  Eigen::MatrixXd P = pose.is_none() ? Eigen::MatrixXd(3 * n, 0) : basis_from_numpy(pose, n, "pose_basis");
  Eigen::MatrixXd S = shape.is_none() ? Eigen::MatrixXd(3 * n, 0) : basis_from_numpy(shape, n, "shape_basis");
  return LatentModel(std::move(t), std::move(P), std::move(S), to_h2_parameters(params));
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<LatentModel>(
      m, "LatentModel",
      "The BaRe-ESA latent model: a template (q̄, F) and pose and shape bases, decoded as\n"
      "q = q̄ + sum_i alpha_i k_i + sum_j alpha_{n+j} h_j, alpha = [pose (n); shape (m)].\n\n"
      "LatentModel(V, F, pose_basis, shape_basis, params=None) builds one from arrays (bases\n"
      "(n, V, 3) and (m, V, 3), either may be None); LatentModel.load(dir) reads a model\n"
      "folder (template.obj, pose_basis.npy, shape_basis.npy, model.json).")
      .def(py::init(&make_model), py::arg("V"), py::arg("F"), py::arg("pose_basis"),
           py::arg("shape_basis"), py::arg("params") = py::none())
      .def_static(
          "load",
          [](const std::string& dir) {
            py::gil_scoped_release release;
            return LatentModel::load(dir);
          },
          py::arg("directory"), "Reads a model folder; raises InputError naming the bad file.")
      .def(
          "save",
          [](const LatentModel& model, const std::string& dir) {
            py::gil_scoped_release release;
            model.save(dir);
          },
          py::arg("directory"), "Writes the model folder atomically, model.json last.")
      .def_property_readonly("template",
                             [](const LatentModel& model) {
                               Mesh t = model.template_mesh();
                               return py::make_tuple(to_numpy(std::move(t.V)), to_numpy(std::move(t.F)));
                             },
                             "(V, F) of the template")
      .def_property_readonly("faces", [](const LatentModel& model) { return to_numpy(Faces(model.faces())); })
      .def_property_readonly("num_vertices", &LatentModel::num_vertices)
      .def_property_readonly("pose_dims", &LatentModel::pose_dims)
      .def_property_readonly("shape_dims", &LatentModel::shape_dims)
      .def_property_readonly("code_size", &LatentModel::code_size)
      .def_property_readonly("pose_basis", [](const LatentModel& model) { return basis_to_numpy(model.pose_basis()); },
                             "(n, V, 3)")
      .def_property_readonly("shape_basis", [](const LatentModel& model) { return basis_to_numpy(model.shape_basis()); },
                             "(m, V, 3)")
      .def_property_readonly("metric", [](const LatentModel& model) { return h2_parameters_dict(model.metric()); },
                             "the H2 weights the model was trained with (dict a0..a2)")
      .def_readwrite("pose_explained_variance", &LatentModel::pose_explained_variance)
      .def_readwrite("shape_explained_variance", &LatentModel::shape_explained_variance)
      .def_readwrite("notes", &LatentModel::notes)
      .def_property_readonly("provenance",
                             [](const LatentModel& model) {
                               return py::module_::import("json").attr("loads")(model.provenance_json);
                             })
      .def(
          "decode",
          [](const LatentModel& model, const py::handle& alpha) -> py::object {
            const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(alpha);
            if (a && a.ndim() == 2) {  // a batch of codes -> (B, V, 3)
              std::vector<Vertices> out(a.shape(0));
              const Eigen::Index k = a.shape(1);
              {
                py::gil_scoped_release release;
                for (size_t b = 0; b < out.size(); ++b)
                  out[b] = model.decode(Eigen::Map<const Eigen::VectorXd>(a.data(b, 0), k));
              }
              return path_to_numpy(out);
            }
            return to_numpy(model.decode(to_vector(alpha, "alpha")));
          },
          py::arg("alpha"),
          "q̄ + B alpha: (V, 3) for a code of code_size entries, (B, V, 3) for a (B, code_size) batch.")
      .def(
          "encode",
          [](const LatentModel& model, const py::handle& q) {
            const Vertices Q = to_vertices(q, "q");
            if (Q.rows() != model.num_vertices())
              throw InputError("q: expected (" + std::to_string(model.num_vertices()) +
                               ", 3) vertex positions of the template's connectivity");
            Eigen::VectorXd alpha;
            {
              py::gil_scoped_release release;
              alpha = model.encode(Q);
            }
            return to_numpy(std::move(alpha));
          },
          py::arg("q"), "The least-squares code (Euclidean in vertex space) of positions q (V, 3).")
      .def(
          "pose_part", [](const LatentModel& model, const py::handle& a) { return to_numpy(model.pose_part(to_vector(a, "alpha"))); },
          py::arg("alpha"))
      .def(
          "shape_part", [](const LatentModel& model, const py::handle& a) { return to_numpy(model.shape_part(to_vector(a, "alpha"))); },
          py::arg("alpha"))
      .def(
          "with_shape",
          [](const LatentModel& model, const py::handle& a, const py::handle& s) {
            return to_numpy(model.with_shape(to_vector(a, "alpha"), to_vector(s, "shape")));
          },
          py::arg("alpha"), py::arg("shape"), "alpha with its shape part replaced.");
}

}  // namespace baresa::python
