#include <baresa/render/image.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/render/render.hpp>
#include <baresa/render/scalar_coloring.hpp>
#include <baresa/core/atomic_file.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"

namespace baresa::cli {
namespace {

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(text);
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!text.empty() && text.back() == ',') out.push_back("");
  return out;
}

void parse_size(const std::string& text, int& w, int& h) {
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos) {
    w = h = static_cast<int>(parse_integer(text, "--size"));
  } else {
    w = static_cast<int>(parse_integer(text.substr(0, x), "--size width"));
    h = static_cast<int>(parse_integer(text.substr(x + 1), "--size height"));
  }
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw UsageError("--size: expected WxH with 1..16384 pixels each, got '" + text + "'");
}

// Above 80 lines: the command's option list and their mutual requirements, read in one place
// so --help and the code list the same options; the colouring is color_by_scalars', the
// picture render()'s.
int run_render(Args& args) {
  const CommonOptions common = common_options(args);
  RenderOptions opts;
  const std::string out = args.required("--out");
  // A file name says PNG; a device or FIFO (/dev/null, a pipe) has no name to check.
  const bool special = std::filesystem::exists(out) && !std::filesystem::is_regular_file(out);
  if (!special && lower_extension(out) != "png")
    throw UsageError("--out " + out + ": only PNG is written; name the file .png");
  opts.view = args.option("--view", "front");
  opts.columns = static_cast<int>(args.integer_in("--grid", 0, 1, 10000));
  if (auto s = args.option("--size")) parse_size(*s, opts.width, opts.height);
  opts.supersample = static_cast<int>(args.integer_in("--supersample", 2, 1, 8));
  const long long samples = static_cast<long long>(opts.width) * opts.height * opts.supersample * opts.supersample;
  if (samples > max_render_samples)
    throw UsageError("--size " + std::to_string(opts.width) + "x" + std::to_string(opts.height) +
                     " with --supersample " + std::to_string(opts.supersample) + " needs " +
                     std::to_string(samples) + " samples; the limit is " +
                     std::to_string(max_render_samples) + " (width x height x S^2)");
  opts.smooth = !args.flag("--flat");
  opts.shared_frame = args.flag("--same-frame");
  const auto scalars_opt = args.option("--scalars");
  const auto range_opt = args.option("--range");
  const std::string cmap = args.option("--colormap", "viridis");
  const auto unit = args.option("--unit");
  const auto faces_opt = args.option("--faces");
  const bool colorbar = args.flag("--colorbar");
  const auto colorbar_label = args.option("--colorbar-label");
  const auto title = args.option("--title");
  const auto labels = args.option("--labels");
  const auto files = args.positionals();
  args.finish();
  if (files.empty()) throw UsageError("expected at least one MESH (see --help)");
  if (unit && !scalars_opt) throw UsageError("--unit needs --scalars");
  if (colorbar_label && !colorbar) throw UsageError("--colorbar-label needs --colorbar");
  if (title) opts.title = *title;
  if (labels) {
    opts.cell_labels = split_commas(*labels);
    if (opts.cell_labels.size() != files.size())
      throw UsageError("--labels: " + std::to_string(opts.cell_labels.size()) + " labels for " +
                       std::to_string(files.size()) + " meshes (one per mesh, comma-separated)");
  }
  if (unit) length_unit_factor(*unit, "--unit");  // a bad unit is refused before reading meshes
  check_output_file(out);
  view_rotation(opts.view);                // reject a bad view before reading meshes
  colormap(Eigen::VectorXd(), 0, 1, cmap);  // and a bad colormap name

  Mesh topology;
  if (faces_opt) topology = read_mesh(*faces_opt);
  std::vector<Mesh> meshes;
  for (const auto& f : files) {
    if (mesh_format_from_path(f) == MeshFormat::Npy) {
      if (!faces_opt) throw InputError(f + ": an NPY file holds vertices only; give --faces MESH");
      Mesh m{read_npy_vertices(f), topology.F};
      validate(m, f);
      meshes.push_back(std::move(m));
    } else {
      meshes.push_back(read_mesh(f));
    }
  }

  ScalarColoring coloring;
  ScalarColoringOptions so;
  if (scalars_opt) {
    so.files = split_commas(*scalars_opt);
    so.colormap = cmap;
    if (range_opt) {
      const auto parts = split_commas(*range_opt);
      if (parts.size() != 2) throw UsageError("--range: expected LO,HI");
      so.range = std::array<double, 2>{parse_double(parts[0], "--range LO"), parse_double(parts[1], "--range HI")};
    }
    so.unit = unit ? *unit : "m";
    so.label = colorbar_label ? *colorbar_label : "";
    so.colorbar = colorbar;
    coloring = color_by_scalars(meshes, so, opts);
  } else if (range_opt || colorbar) {
    throw UsageError(std::string(range_opt ? "--range" : "--colorbar") + " needs --scalars");
  }

  progress("rendering " + std::to_string(meshes.size()) + " mesh(es), view " + opts.view);
  const auto t0 = std::chrono::steady_clock::now();
  const Image img = render(meshes, opts, coloring.colors);
  write_png(out, img);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (common.json) {
    nlohmann::json j{{"out", out},   {"width", img.width}, {"height", img.height},
                     {"view", opts.view}, {"meshes", files}, {"columns", opts.columns > 0 ? std::min<int>(opts.columns, static_cast<int>(files.size())) : static_cast<int>(files.size())}};
    if (scalars_opt) {
      j["scalar_range"] = {coloring.range[0], coloring.range[1]};
      j["colormap"] = cmap;
      j["unit"] = so.unit;
      j["colorbar_range"] = {opts.colorbar_range[0], opts.colorbar_range[1]};  // in unit
    }
    add_host_compute_fields(j, seconds);
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

// --help: the "### baresa render" section of docs/commands.md.
const CommandRegistration reg({"render", "render meshes to a PNG (shaded, depth-buffered, grid, error maps)", "", run_render});

}  // namespace
}  // namespace baresa::cli
