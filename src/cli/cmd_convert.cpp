#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_convert(Args& args) {
  const CommonOptions common = common_options(args);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected IN and OUT (see --help)");
  const auto& in = files[0];
  const auto& out = files[1];
  const MeshFormat in_format = mesh_format_from_path(in);
  const MeshFormat out_format = mesh_format_from_path(out);
  check_output_file(out);
  Mesh mesh;
  if (in_format == MeshFormat::Npy) {
    if (out_format != MeshFormat::Npy)
      throw InputError(in + ": an NPY file holds vertex positions only; it converts to NPY only");
    mesh.V = read_npy_vertices(in);
  } else {
    mesh = read_mesh(in);
  }
  write_mesh(out, mesh);
  if (common.json)
    std::cout << nlohmann::json{{"in", in}, {"out", out}, {"vertices", mesh.V.rows()},
                                {"faces", mesh.F.rows()}}
                     .dump(2)
              << "\n";
  return 0;
}

// --help: the "### baresa convert" section of docs/commands.md.
const CommandRegistration reg({"convert", "convert meshes between OBJ and PLY (and V arrays to NPY)", "", run_convert});

}  // namespace
}  // namespace baresa::cli
