#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/core/atomic_file.hpp>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_scan(Args& args) {
  const CommonOptions common = common_options(args);
  ScanOptions o;
  const std::string out = args.required("--out");
  o.voxel = args.number("--voxel", o.voxel);
  o.noise = args.number_nonnegative("--noise", 0.0) / 1000.0;  // millimetres here, metres in ScanOptions
  o.holes = args.int_value("--holes", 0);
  o.hole_radius = args.number("--hole-radius", o.hole_radius);
  o.partial = args.flag("--partial");
  o.cameras = args.int_value("--cameras", o.cameras);
  o.project = !args.flag("--no-project");
  o.close_radius = args.int_value("--close", o.close_radius);
  o.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", 0));
  const auto corr = args.option("--correspondence");
  const auto files = args.positionals();
  args.finish();
  args.needs("--cameras", "--partial");
  args.needs("--hole-radius", "--holes");
  if (files.size() != 1) throw UsageError("expected one MESH (see --help)");
  check_scan_options(o);  // the library's ranges, before any file is read or written
  // Every output is checked before any work, so a bad one leaves nothing behind.
  if (mesh_format_from_path(out) == MeshFormat::Npy)
    throw UsageError("--out " + out + ": a scan is a mesh; name it .ply or .obj");
  check_output_file(out);
  std::vector<std::string> corr_files;
  if (corr)
    for (const char* suffix : {"_source_face.npy", "_source_barycentric.npy", "_noise_offset.npy"}) {
      corr_files.push_back(*corr + suffix);
      check_output_file(corr_files.back());
    }

  const Mesh input = read_mesh(files[0]);
  progress("scanning " + files[0] + " at a voxel of " + std::to_string(o.voxel) + " m");
  const auto t0 = std::chrono::steady_clock::now();
  ScanResult s;
  try {
    s = simulate_scan_detailed(input, o);
  } catch (const InputError& e) {
    throw InputError(files[0] + ": " + e.what());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Correspondences first, the scan last: a failure leaves no scan without its ground truth.
  if (corr) {
    write_npy(corr_files[0], Eigen::MatrixXd(s.source_face.cast<double>()), NpyType::Int32);
    write_npy(corr_files[1], s.source_barycentric);
    write_npy(corr_files[2], Eigen::MatrixXd(s.noise_offset));
  }
  write_mesh(out, s.mesh);
  const MeshReport r = report(s.mesh);
  if (common.json) {
    nlohmann::json j{{"in", files[0]},
                     {"out", out},
                     {"vertices", r.vertices},
                     {"faces", r.faces},
                     {"remeshed_vertices", s.remeshed_vertices},
                     {"boundary_edges", r.boundary_edges},
                     {"components", r.components},
                     {"holes_cut", s.holes_cut},
                     {"signed_volume", r.signed_volume}};
    if (corr) j["correspondence"] = corr_files;
    add_host_compute_fields(j, seconds);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %lld vertices, %lld faces, %lld boundary edges, %d holes cut, %.3f s\n",
                out.c_str(), static_cast<long long>(r.vertices), static_cast<long long>(r.faces),
                static_cast<long long>(r.boundary_edges), s.holes_cut, seconds);
  }
  return 0;
}

// --help: the "### baresa scan" section of docs/commands.md.
const CommandRegistration reg({"scan", "simulate a 3-D scan of a mesh (re-meshing, partial view, holes, noise)", "", run_scan});

}  // namespace
}  // namespace baresa::cli
