#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_info(Args& args) {
  const CommonOptions common = common_options(args);
  const auto files = args.positionals();
  args.finish();
  if (files.empty()) throw UsageError("expected at least one MESH (see --help)");
  nlohmann::json all = nlohmann::json::array();
  for (const auto& path : files) {
    const Mesh mesh = read_mesh(path);
    const MeshReport r = report(mesh);
    if (common.json) {
      all.push_back({{"file", path},
                     {"vertices", r.vertices},
                     {"faces", r.faces},
                     {"area", r.area},
                     {"bbox_min", {r.bbox_min.x(), r.bbox_min.y(), r.bbox_min.z()}},
                     {"bbox_max", {r.bbox_max.x(), r.bbox_max.y(), r.bbox_max.z()}},
                     {"edges", r.edges},
                     {"boundary_edges", r.boundary_edges},
                     {"non_manifold_edges", r.non_manifold_edges},
                     {"components", r.components},
                     {"zero_area_faces", r.zero_area_faces},
                     {"unreferenced_vertices", r.unreferenced_vertices},
                     {"euler_characteristic", r.euler_characteristic},
                     {"signed_volume", r.signed_volume}});
      continue;
    }
    std::printf("%s\n", path.c_str());
    std::printf("  vertices            %lld\n", static_cast<long long>(r.vertices));
    std::printf("  faces               %lld\n", static_cast<long long>(r.faces));
    std::printf("  total area          %.6g m^2\n", r.area);
    std::printf("  bounding box        [%.6g, %.6g, %.6g] .. [%.6g, %.6g, %.6g] m\n", r.bbox_min.x(),
                r.bbox_min.y(), r.bbox_min.z(), r.bbox_max.x(), r.bbox_max.y(), r.bbox_max.z());
    std::printf("  boundary edges      %lld\n", static_cast<long long>(r.boundary_edges));
    std::printf("  components          %lld\n", static_cast<long long>(r.components));
    std::printf("  non-manifold edges  %lld\n", static_cast<long long>(r.non_manifold_edges));
    std::printf("  zero-area faces     %lld\n", static_cast<long long>(r.zero_area_faces));
    std::printf("  unreferenced verts  %lld\n", static_cast<long long>(r.unreferenced_vertices));
    std::printf("  euler characteristic %lld\n", static_cast<long long>(r.euler_characteristic));
    std::printf("  signed volume       %.6g m^3\n", r.signed_volume);
  }
  if (common.json) std::cout << (all.size() == 1 ? all[0] : all).dump(2) << "\n";
  return 0;
}

// --help: the "### baresa info" section of docs/commands.md.
const CommandRegistration reg({"info", "vertices, faces, area, bounding box and topology of meshes", "", run_info});

}  // namespace
}  // namespace baresa::cli
