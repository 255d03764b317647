#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/scan/scan.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_scan(Args& args) {
  const CommonOptions common = common_options(args);
  ScanOptions o;
  const std::string out = args.required("--out");
  o.voxel = args.number("--voxel", o.voxel);
  o.noise = args.number("--noise", 0.0) / 1000.0;  // millimetres on the command line
  o.holes = static_cast<int>(args.integer("--holes", 0));
  o.hole_radius = args.number("--hole-radius", o.hole_radius);
  o.partial = args.flag("--partial");
  o.cameras = static_cast<int>(args.integer("--cameras", o.cameras));
  o.project = !args.flag("--no-project");
  o.close_radius = static_cast<int>(args.integer("--close", o.close_radius));
  const long long seed = args.integer("--seed", 0);
  if (seed < 0) throw UsageError("--seed: expected a non-negative integer");
  o.seed = static_cast<std::uint64_t>(seed);
  const auto corr = args.option("--correspondence");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) throw UsageError("expected one MESH (see --help)");
  if (!(o.voxel > 0)) throw UsageError("--voxel: expected a positive number of metres");
  if (o.noise < 0) throw UsageError("--noise: expected a non-negative number of millimetres");
  if (o.holes < 0) throw UsageError("--holes: expected a non-negative count");
  if (o.cameras < 1) throw UsageError("--cameras: expected at least 1");
  if (o.close_radius < 0) throw UsageError("--close: expected a non-negative number of voxels");
  mesh_format_from_path(out);  // reject an unknown output extension before working

  const Mesh input = read_mesh(files[0]);
  progress("scanning " + files[0] + " at a voxel of " + std::to_string(o.voxel) + " m");
  ScanResult s;
  try {
    s = simulate_scan_detailed(input, o);
  } catch (const InputError& e) {
    throw InputError(files[0] + ": " + e.what());
  }
  write_mesh(out, s.mesh);
  if (corr) {
    write_npy(*corr + "_source_face.npy", Eigen::MatrixXd(s.source_face.cast<double>()), NpyType::Int32);
    write_npy(*corr + "_source_barycentric.npy", s.source_barycentric);
    write_npy(*corr + "_noise_offset.npy", Eigen::MatrixXd(s.noise_offset));
  }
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
    if (corr)
      j["correspondence"] = {*corr + "_source_face.npy", *corr + "_source_barycentric.npy",
                             *corr + "_noise_offset.npy"};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %lld vertices, %lld faces, %lld boundary edges\n", out.c_str(),
                static_cast<long long>(r.vertices), static_cast<long long>(r.faces),
                static_cast<long long>(r.boundary_edges));
  }
  return 0;
}

const CommandRegistration reg(
    {"scan", "simulate a 3-D scan of a mesh (re-meshing, partial view, holes, noise)",
     "usage: baresa scan MESH --out SCAN.ply|.obj [--voxel M] [--noise MM] [--holes H]\n"
     "                   [--hole-radius M] [--partial] [--cameras C] [--close R]\n"
     "                   [--no-project] [--seed S] [--correspondence PREFIX] [--json]\n\n"
     "An unregistered scan of any triangle mesh (closed, or with small holes): its signed\n"
     "distance is re-meshed by marching tetrahedra on a grid of --voxel metres (default\n"
     "0.01; the mean edge is about half of it), the vertices are projected onto the input\n"
     "(unless --no-project), outside space narrower than --close R voxels (default 1;\n"
     "cavities, slits) is filled; then optionally only what --cameras C (default 4) around\n"
     "the vertical axis see is kept (--partial), H patches of radius about --hole-radius\n"
     "metres (default 0.05) are removed, and Gaussian noise of --noise millimetres is added\n"
     "along the normals. The same --seed gives a bitwise identical file.\n\n"
     "  --correspondence PREFIX  also write PREFIX_source_face.npy (int32, the input face of\n"
     "                   each scan vertex), PREFIX_source_barycentric.npy (its weights) and\n"
     "                   PREFIX_noise_offset.npy (metres): the ground truth\n"
     "  --json           print a summary object\n\n"
     "Exit status: 0 success, 2 bad input or usage.\n",
     run_scan});

}  // namespace
}  // namespace baresa::cli
