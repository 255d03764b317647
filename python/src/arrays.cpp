#include "arrays.hpp"

#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

namespace baresa::python {
namespace {

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  if (a.ndim() == 1) s << ",";
  s << ")";
  return s.str();
}

// Any float or integer array-like as C-contiguous float64; raises for other dtypes.
py::array_t<double, py::array::c_style> as_float64(const py::handle& h, const std::string& name,
                                                   const char* expected) {
  py::array a = py::array::ensure(h);
  if (!a) throw InputError(name + ": expected " + std::string(expected) + ", got " +
                           std::string(py::str(py::type::handle_of(h).attr("__name__"))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw InputError(name + ": expected " + std::string(expected) + ", got dtype " +
                     std::string(py::str(a.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

template <class Matrix>
py::array_t<typename Matrix::Scalar> owned_array(Matrix&& m, std::vector<py::ssize_t> shape) {
  auto* p = new Matrix(std::move(m));
  py::capsule owner(p, [](void* q) { delete static_cast<Matrix*>(q); });
  return py::array_t<typename Matrix::Scalar>(shape, p->data(), owner);
}

}  // namespace

Vertices to_vertices(const py::handle& h, const std::string& name) {
  const auto a = as_float64(h, name, "a float (n, 3) array");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(name + ": expected a float (n, 3) array, got shape " + shape_text(a));
  Vertices V(a.shape(0), 3);
  if (V.size() > 0) std::memcpy(V.data(), a.data(), sizeof(double) * V.size());
  return V;
}

Faces to_faces(const py::handle& h, const std::string& name) {
  py::array a = py::array::ensure(h);
  if (!a) throw InputError(name + ": expected an integer (m, 3) array");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw InputError(name + ": expected an integer (m, 3) array, got dtype " +
                     std::string(py::str(a.dtype())));
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(name + ": expected an integer (m, 3) array, got shape " + shape_text(a));
  const auto b = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  Faces F(b.shape(0), 3);
  const std::int64_t* d = b.data();
  for (Eigen::Index i = 0; i < F.size(); ++i) {
    if (d[i] < 0 || d[i] > std::numeric_limits<int>::max())
      throw InputError(name + ": face " + std::to_string(i / 3) + " references vertex " +
                       std::to_string(d[i]));
    F.data()[i] = static_cast<int>(d[i]);
  }
  return F;
}

std::vector<Vertices> to_path(const py::handle& h, const std::string& name) {
  const auto a = as_float64(h, name, "a float (N, n, 3) array");
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw InputError(name + ": expected a float (N, n, 3) array, got shape " + shape_text(a));
  std::vector<Vertices> path(a.shape(0), Vertices(a.shape(1), 3));
  const size_t per = sizeof(double) * a.shape(1) * 3;
  for (size_t i = 0; i < path.size(); ++i)
    if (per > 0) std::memcpy(path[i].data(), a.data() + i * a.shape(1) * 3, per);
  return path;
}

Eigen::VectorXd to_vector(const py::handle& h, const std::string& name) {
  const auto a = as_float64(h, name, "a float 1-D array");
  if (a.ndim() != 1) throw InputError(name + ": expected a 1-D array, got shape " + shape_text(a));
  Eigen::VectorXd v(a.shape(0));
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = a.data()[i];
  return v;
}

Mesh to_mesh(const py::handle& V, const py::handle& F, const std::string& name) {
  Mesh m{to_vertices(V, name + " V"), to_faces(F, name + " F")};
  validate(m, name);
  return m;
}

py::array_t<double> to_numpy(Vertices&& V) {
  const py::ssize_t n = V.rows();
  return owned_array(std::move(V), {n, 3});
}
py::array_t<int> to_numpy(Faces&& F) {
  const py::ssize_t n = F.rows();
  return owned_array(std::move(F), {n, 3});
}
py::array_t<double> to_numpy(Eigen::VectorXd&& v) {
  const py::ssize_t n = v.size();
  return owned_array(std::move(v), {n});
}

py::array_t<double> path_to_numpy(const std::vector<Vertices>& path) {
  const py::ssize_t N = static_cast<py::ssize_t>(path.size());
  const py::ssize_t n = path.empty() ? 0 : path[0].rows();
  py::array_t<double> a({N, n, py::ssize_t(3)});
  for (py::ssize_t i = 0; i < N; ++i)
    std::memcpy(a.mutable_data(i), path[i].data(), sizeof(double) * n * 3);
  return a;
}

H2Parameters to_h2_parameters(const py::handle& h) {
  H2Parameters p;
  if (h.is_none()) return p;
  if (py::isinstance<py::str>(h)) return parse_h2_parameters(h.cast<std::string>(), "params");
  double* fields[6] = {&p.a0, &p.a1, &p.b1, &p.c1, &p.d1, &p.a2};
  const char* names[6] = {"a0", "a1", "b1", "c1", "d1", "a2"};
  if (py::isinstance<py::dict>(h)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    for (const auto& item : d) {
      const std::string key = py::str(item.first);
      int k = 0;
      while (k < 6 && key != names[k]) ++k;
      if (k == 6) throw InputError("params: unknown key '" + key + "' (expected a0, a1, b1, c1, d1, a2)");
      *fields[k] = item.second.cast<double>();
    }
  } else {
    const auto v = to_vector(h, "params");
    if (v.size() != 6)
      throw InputError("params: expected 6 numbers a0,a1,b1,c1,d1,a2, got " + std::to_string(v.size()));
    for (int k = 0; k < 6; ++k) *fields[k] = v[k];
  }
  for (int k = 0; k < 6; ++k)
    if (!std::isfinite(*fields[k]) || *fields[k] < 0)
      throw InputError(std::string("params: ") + names[k] + " must be a finite number >= 0");
  return p;
}

py::dict h2_parameters_dict(const H2Parameters& p) {
  py::dict d;
  d["a0"] = p.a0, d["a1"] = p.a1, d["b1"] = p.b1, d["c1"] = p.c1, d["d1"] = p.d1, d["a2"] = p.a2;
  return d;
}

py::dict h2_terms_dict(const H2Terms& t) {
  py::dict d;
  d["a0"] = t.a0, d["a1"] = t.a1, d["b1"] = t.b1, d["c1"] = t.c1, d["d1"] = t.d1, d["a2"] = t.a2;
  return d;
}

std::string device_spec(const py::handle& device) {
  if (device.is_none()) return {};
  if (py::isinstance<py::bool_>(device)) throw InputError("device: expected None, an index or a name");
  if (py::isinstance<py::int_>(device)) return std::to_string(device.cast<long long>());
  if (py::isinstance<py::str>(device)) return device.cast<std::string>();
  throw InputError("device: expected None, an index or a name");
}

QuietScope::QuietScope(bool quiet) : quiet_(quiet), previous_(progress_enabled()) {
  if (quiet_) set_progress_enabled(false);
}
QuietScope::~QuietScope() {
  if (quiet_) set_progress_enabled(previous_);
}

}  // namespace baresa::python
