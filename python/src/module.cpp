// The `baresa` Python module: meshes as (V, F) NumPy pairs, the varifold and H2 engines,
// matching and the latent model. Errors: baresa.InputError (a ValueError) with the CLI's
// message, baresa.DeviceError (a RuntimeError) with the OpenCL error name; other C++
// exceptions become RuntimeError. Long calls release the GIL.
#include <baresa/cl/context.hpp>
#include <baresa/cl/device.hpp>
#include <baresa/cl/error.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/progress.hpp>

#include "arrays.hpp"

namespace baresa::python {

void bind_core(py::module_& m) {
  m.def(
      "load_mesh",
      [](const std::string& path) {
        Mesh mesh;
        {
          py::gil_scoped_release release;
          mesh = read_mesh(path);
        }
        return py::make_tuple(to_numpy(std::move(mesh.V)), to_numpy(std::move(mesh.F)));
      },
      py::arg("path"),
      "Reads an OBJ, PLY or NPY file; returns (V, F): float64 (n, 3) and int32 (m, 3) (no rows\n"
      "for an NPY vertex array). Raises InputError (a ValueError) naming the file.");
  m.def(
      "save_mesh",
      [](const std::string& path, const py::handle& V, const py::handle& F) {
        const Mesh mesh = to_mesh(V, F, path);
        py::gil_scoped_release release;
        write_mesh(path, mesh);
      },
      py::arg("path"), py::arg("V"), py::arg("F"),
      "Writes (V, F) as OBJ or PLY (by the extension), atomically.");
  m.def(
      "mesh_info",
      [](const py::handle& V, const py::handle& F) {
        const MeshReport r = report(to_mesh(V, F, "mesh"));
        py::dict d;
        d["vertices"] = r.vertices;
        d["faces"] = r.faces;
        d["area"] = r.area;
        return d;
      },
      py::arg("V"), py::arg("F"), "Vertex and face counts and the area of (V, F).");
  m.def(
      "devices",
      [] {
        py::list out;
        for (const auto& d : cl::enumerate_devices()) {
          py::dict e;
          e["index"] = d.index;
          e["name"] = d.name;
          e["platform"] = d.platform_name;
          e["type"] = d.type_name();
          e["version"] = d.version;
          e["compute_units"] = d.compute_units;
          e["global_memory"] = d.global_memory;
          e["fp64"] = d.fp64;
          out.append(e);
        }
        return out;
      },
      "The OpenCL devices (dicts: index, name, platform, type, version, compute_units,\n"
      "global_memory, fp64), as `baresa devices` lists them.");
  m.def(
      "set_progress", [](bool enabled) { set_progress_enabled(enabled); }, py::arg("enabled"),
      "Turns the progress lines on stderr on or off for the whole process (quiet=True on a\n"
      "call turns them off for that call).");
  m.def(
      "_raise_device_error",
      [](int status) { cl::check(static_cast<cl_int>(status), "clTestCall", "raised on request"); },
      py::arg("status"),
      "Testing aid: raises the DeviceError the library raises for an OpenCL status code.");
}

}  // namespace baresa::python

PYBIND11_MODULE(baresa, m) {
  namespace bp = baresa::python;
  namespace py = pybind11;
  m.doc() =
      "baresa: Basis Restricted Elastic Shape Analysis on OpenCL devices.\n\n"
      "Meshes are (V, F) pairs of NumPy arrays: V float64 (n, 3) in metres, F integer (m, 3).";
  m.attr("__version__") = "0.1.0";
  py::register_exception<baresa::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<baresa::DeviceError>(m, "DeviceError", PyExc_RuntimeError);
  bp::bind_core(m);
  bp::bind_varifold(m);
  bp::bind_h2(m);
  bp::bind_match(m);
  bp::bind_model(m);
  bp::bind_latent(m);
  bp::bind_synth(m);
}
