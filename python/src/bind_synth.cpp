// Synthetic data sets with ground truth written into folders (synth/dataset_folders.hpp), as
// `baresa synth scans | identities`: the folder is written all or nothing (OutputFolder).
#include <baresa/core/error.hpp>
#include <baresa/core/output_folder.hpp>
#include <baresa/synth/dataset_folders.hpp>

#include "arrays.hpp"
#include "json_value.hpp"

namespace baresa::python {
namespace {

synth::DatasetOptions dataset_options(const std::string& body, int resolution, bool lowres, std::uint64_t seed,
                                      const std::string& format) {
  synth::DatasetOptions o;
  o.body = body;
  o.resolution = resolution;
  o.lowres = lowres;
  o.seed = seed;
  if (format != "ply" && format != "obj") throw InputError("format: expected ply or obj, got '" + format + "'");
  o.format = format;
  return o;
}

// Puts the folder in place and returns the summary with the files written.
template <class Write>
py::dict write_dataset(const std::string& out, bool overwrite, bool quiet, Write&& write) {
  synth::DatasetSummary s;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    OutputFolder folder(out, overwrite);
    s = write(folder.staging());
    folder.commit();
  }
  py::dict info = to_dict(s.summary);
  info["files"] = s.files;
  return info;
}

}  // namespace

void bind_synth(py::module_& m) {
  m.def(
      "synth_scans",
      [](const std::string& out, const std::string& body, int count, std::uint64_t seed, const std::string& motions,
         double noise_mm, int holes, double hole_radius, bool partial, int cameras, double voxel,
         const std::string& topology, int resolution, bool lowres, const std::string& format, bool overwrite,
         bool quiet) {
        const synth::ScanSetOptions o{count, motions, noise_mm, holes, hole_radius, partial, cameras, voxel, topology};
        const synth::DatasetOptions d = dataset_options(body, resolution, lowres, seed, format);
        return write_dataset(out, overwrite, quiet, [&](const std::string& dir) { return synth::write_scan_set(dir, d, o); });
      },
      py::arg("out"), py::arg("body") = "mannequin", py::arg("count") = 1, py::arg("seed") = 0,
      py::arg("motions") = "all", py::arg("noise_mm") = 0.0, py::arg("holes") = 0, py::arg("hole_radius") = 0.05,
      py::arg("partial") = false, py::arg("cameras") = 4, py::arg("voxel") = 0.01, py::arg("topology") = "",
      py::arg("resolution") = 2500, py::arg("lowres") = false, py::arg("format") = "ply",
      py::arg("overwrite") = false, py::arg("quiet") = false,
      "Simulated scans of shaped bodies in random motion frames with their ground truth, as\n"
      "`baresa synth scans`, written into the folder out (manifest.json lists every file).\n"
      "Returns the summary: command, count, files.");
  m.def(
      "synth_identities",
      [](const std::string& out, const std::string& body, int count, const std::string& pose, std::uint64_t seed,
         int resolution, bool lowres, const std::string& format, bool overwrite, bool quiet) {
        const synth::IdentitySetOptions o{count, pose};
        const synth::DatasetOptions d = dataset_options(body, resolution, lowres, seed, format);
        return write_dataset(out, overwrite, quiet,
                             [&](const std::string& dir) { return synth::write_identity_set(dir, d, o); });
      },
      py::arg("out"), py::arg("body") = "mannequin", py::arg("count") = 1, py::arg("pose") = "rest",
      py::arg("seed") = 0, py::arg("resolution") = 2500, py::arg("lowres") = false, py::arg("format") = "ply",
      py::arg("overwrite") = false, py::arg("quiet") = false,
      "Identities (shape coefficients drawn from the seed) in one pose, as `baresa synth\n"
      "identities`, written into the folder out. Returns the summary: command, count, files.");
}

}  // namespace baresa::python
