// LatentModel.register_sequence: a sequence of scans as one latent path
// (model/sequence_registration.hpp), as `baresa register-sequence` without its folders.
#include <baresa/core/error.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/model/sequence_registration.hpp>

#include "arrays.hpp"

namespace baresa::python {
namespace {

py::tuple register_sequence_py(const LatentModel& model, const py::sequence& scans, double fps,
                               double temporal_weight, int window, bool free_shape, double search_ratio,
                               const std::string& align, const py::handle& device, bool quiet) {
  SequenceOptions so;
  so.fps = fps;
  so.temporal_weight = temporal_weight;
  so.window = window;
  so.free_shape = free_shape;
  so.search_ratio = search_ratio;
  so.progress = !quiet;
  so.registration.alignment = pre_alignment_from_string(align);
  so.registration.progress = !quiet;
  so.registration.alignment_options.progress = !quiet;
  so.registration.varifold_compute.device = so.registration.h2_compute.device = device_spec(device);
  // Every scan converted (and checked) while the GIL is held; None is a missing frame.
  std::vector<SequenceFrame> frames;
  for (py::ssize_t k = 0; k < static_cast<py::ssize_t>(scans.size()); ++k) {
    SequenceFrame f;
    f.name = "frame " + std::to_string(k);
    const py::handle item = scans[k];
    if (item.is_none()) {
      f.problem = "frame " + std::to_string(k) + ": missing (None)";
    } else {
      const py::tuple t = py::reinterpret_borrow<py::object>(item).cast<py::tuple>();
      if (t.size() != 2) throw InputError("scans[" + std::to_string(k) + "]: expected (V, F) or None");
      Mesh scan = to_mesh(t[0], t[1], "scans[" + std::to_string(k) + "]");
      if (scan.F.rows() == 0) throw InputError("scans[" + std::to_string(k) + "]: no faces (a scan needs faces)");
      check_scan_units(scan, model, so.registration.alignment, "scans[" + std::to_string(k) + "]");
      f.scan = std::move(scan);
    }
    frames.push_back(std::move(f));
  }
  SequenceResult r;
  std::vector<std::string> reports;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, so.registration.h2_compute);
    r = register_sequence(
        model, static_cast<int>(frames.size()), [&](int k) { return frames[k]; }, so, &context);
    for (const auto& f : r.frames) {
      std::string report = f.status == "registered"
                               ? registration_report_json(model, f.registration, so.registration, context, f.scan)
                               : bridged_frame_report_json(model, f);
      reports.push_back(std::move(report));
    }
  }
  py::list infos;
  const auto json_loads = py::module_::import("json").attr("loads");
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    py::dict info = json_loads(reports[i]).cast<py::dict>();
    info["sequence"] = json_loads(sequence_frame_json(r.frames[i]));
    info["registered"] = to_numpy(r.frames[i].registration.registered_in_scan_frame().V);
    infos.append(info);
  }
  py::array_t<double> codes({static_cast<py::ssize_t>(r.codes.rows()), static_cast<py::ssize_t>(r.codes.cols())});
  for (Eigen::Index i = 0; i < r.codes.rows(); ++i)
    for (Eigen::Index j = 0; j < r.codes.cols(); ++j) codes.mutable_at(i, j) = r.codes(i, j);
  return py::make_tuple(codes, infos);
}

}  // namespace

void bind_sequence(py::module_& m) {
  py::class_<LatentModel> cls = py::reinterpret_borrow<py::class_<LatentModel>>(m.attr("LatentModel"));
  cls.def("register_sequence", &register_sequence_py, py::arg("scans"), py::arg("fps") = 15.0,
          py::arg("temporal_weight") = SequenceOptions{}.temporal_weight, py::arg("window") = SequenceOptions{}.window,
          py::arg("free_shape") = false, py::arg("search_ratio") = SequenceOptions{}.search_ratio,
          py::arg("align") = "rigid", py::arg("device") = py::none(), py::arg("quiet") = false,
          "A sequence of scans as one latent path, as `baresa register-sequence`: scans is a list of\n"
          "(V, F) pairs in metres, None for a missing frame (bridged: its code interpolated by the\n"
          "path energy). Returns (codes (T, k), infos): one dict per frame with the keys of\n"
          "register's result.json (a bridged frame: status, reason, code, alignment), 'sequence'\n"
          "(data, energy_to_previous, seconds, searched, status) and registered (V, 3) in the\n"
          "scan's frame.");
}

}  // namespace baresa::python
