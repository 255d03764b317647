// libFuzzer target: model.json alone, in a model folder whose other files are the valid
// tetrahedron model (tests/assets/model_tetra, copied in at start), so every mutation reaches
// the field checks of LatentModel::load. What loads is used as `baresa model info` uses it
// (metric, explained variances, notes, provenance) and decoded. Seeds: fuzz/corpus/fuzz_model_json.
#include <baresa/model/latent_model.hpp>
#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"

namespace {

// template.obj and the two 1-vector bases of the tetrahedron model (4 vertices).
void write_fixed_parts(const std::string& dir) {
  baresa::fuzz::write_text(dir + "/template.obj",
                           "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string npy("\x93NUMPY\x01\x00", 8);  // magic, version 1.0
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 4, 3), }";
  while ((10 + header.size() + 1) % 64) header += ' ';
  header += '\n';
  npy += static_cast<char>(header.size() & 0xff);
  npy += static_cast<char>(header.size() >> 8);
  npy += header;
  for (int i = 0; i < 12; ++i) {
    const double v = 0.1 * (i % 3 == 0) - 0.05 * (i % 5 == 1);
    npy.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  baresa::fuzz::write_text(dir + "/pose_basis.npy", npy);
  baresa::fuzz::write_text(dir + "/shape_basis.npy", npy);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const std::string d = baresa::fuzz::scratch() + "/model_json";
    std::filesystem::create_directories(d);
    write_fixed_parts(d);
    return d;
  }();
  baresa::fuzz::write_bytes(dir + "/model.json", data, size);
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::LatentModel m = baresa::LatentModel::load(dir);
    if (m.num_vertices() != 4) std::abort();
    const baresa::Vertices V = m.decode(Eigen::VectorXd::Ones(m.code_size()));
    if (!V.allFinite()) std::abort();
    double total = 0;
    for (double v : m.pose_explained_variance) total += v;
    for (double v : m.shape_explained_variance) total += v;
    (void)total;
    for (const auto& n : m.notes) (void)n.size();
    // Provenance is kept as JSON text that must parse again (model info prints it).
    if (!m.provenance_json.empty() && nlohmann::json::parse(m.provenance_json, nullptr, false).is_discarded())
      std::abort();
  });
  return 0;
}
