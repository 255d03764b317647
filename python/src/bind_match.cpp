// baresa.match: unparametrised H2 matching of a source mesh onto a target (the library's
// match(), as `baresa match` runs it).
#include <baresa/core/error.hpp>
#include <baresa/match/match_report.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/registration.hpp>
#include <nlohmann/json.hpp>

#include "arrays.hpp"
#include "json_value.hpp"

namespace baresa::python {
namespace {

Schedule to_schedule(const py::handle& schedule) {
  if (py::isinstance<py::str>(schedule)) return load_schedule(schedule.cast<std::string>());
  if (py::isinstance<py::dict>(schedule)) {
    const std::string text = py::module_::import("json").attr("dumps")(schedule).cast<std::string>();
    return parse_schedule(text, "schedule");
  }
  throw InputError("schedule: expected a built-in name, a JSON file path or a dict");
}

py::tuple run_match(const py::handle& V, const py::handle& F, const py::handle& VT,
                    const py::handle& FT, const py::handle& schedule, int points,
                    const py::handle& params, bool symmetric, const std::string& align,
                    bool truncate, const std::string& sum_method, const std::string& backend, const py::handle& device,
                    bool quiet, const std::string& source_name, const std::string& target_name) {
  MatchOptions mo;
  mo.parameters = to_h2_parameters(params);
  mo.schedule = to_schedule(schedule);
  mo.points = points;
  mo.symmetric = symmetric;
  const PreAlignment alignment = pre_alignment_from_string(align);  // as the CLI's --align
  mo.align = alignment != PreAlignment::None;
  mo.alignment.scale = alignment == PreAlignment::Similarity;
  mo.truncate = truncate;
  mo.sum_method = sum_method_from_string(sum_method);
  mo.progress = !quiet;
  mo.alignment.progress = !quiet;
  mo.varifold_compute.device = mo.h2_compute.device = device_spec(device);
  mo.varifold_compute.backend = mo.h2_compute.backend = backend_from_string(backend, "backend");
  const Mesh source = to_mesh(V, F, source_name);
  const Mesh target = to_mesh(VT, FT, target_name);
  MatchResult r;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    r = match(source, target, mo);
    report = match_report_json(r, mo, source_name, target_name);
  }
  py::dict info = to_dict(report);
  py::array_t<double> path = path_to_numpy(r.path);
  Vertices aligned = std::move(r.target.V);
  info["target_vertices"] = to_numpy(std::move(aligned));
  return py::make_tuple(path, info);
}

}  // namespace

void bind_match(py::module_& m) {
  m.def("match", &run_match, py::arg("V"), py::arg("F"), py::arg("VT"), py::arg("FT"),
        py::arg("schedule") = "body", py::arg("points") = 0, py::arg("params") = py::none(),
        py::arg("symmetric") = false, py::arg("align") = "none", py::arg("truncate") = false,
        py::arg("sum_method") = "auto", py::arg("backend") = "opencl", py::arg("device") = py::none(),
        py::arg("quiet") = false, py::arg("source_name") = "source",
        py::arg("target_name") = "target",
        "Matches the source (V, F) onto the target (VT, FT) of any connectivity: a path\n"
        "q_0 = source .. q_{N-1} minimising E + lambda D_sigma(q_{N-1}, T) / <T,T> through the\n"
        "stages of a schedule (a built-in name: body, body-coarse, generic; a JSON file; or a\n"
        "dict of the JSON form), as `baresa match` does.\n\n"
        "Returns (path, info): path float64 (N, n, 3) with the source's faces F; info the dict\n"
        "of `baresa match`'s match.json (source, target, schedule, parameters, symmetric,\n"
        "compute, points, energy, terms, seconds, stages, alignment with align) without 'files',\n"
        "plus 'target_vertices': the target's vertices as matched (aligned with align).\n"
        "backend: 'opencl' or 'reference' (plain C++, slow), as the CLI's --backend. Progress\n"
        "goes to stderr unless quiet=True. points, params, symmetric, align ('none', 'rigid',\n"
        "'similarity'), truncate, sum_method: as the CLI's --points, --params, --symmetric,\n"
        "--align, --truncate, --sum-method.");
}

}  // namespace baresa::python
