// libFuzzer target: LatentModel::load on a model folder assembled from the fuzz bytes. The
// input is split at the separator line "\n=====\n" into model.json, template.obj,
// pose_basis.npy and shape_basis.npy (missing parts: file absent), written to a scratch folder.
// Seeds: fuzz/corpus/fuzz_model (small valid models in this form, and near misses).
#include <baresa/model/latent_model.hpp>
#include <filesystem>
#include <string_view>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const char* const names[] = {"model.json", "template.obj", "pose_basis.npy",
                                      "shape_basis.npy"};
  const std::string dir = baresa::fuzz::scratch() + "/model";
  fs::create_directories(dir);
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::string_view sep = "\n=====\n";
  std::size_t at = 0;
  for (const char* name : names) {
    const std::string path = dir + "/" + name;
    if (at > all.size()) {
      std::error_code ec;
      fs::remove(path, ec);
      continue;
    }
    std::size_t end = all.find(sep, at);
    if (end == std::string_view::npos) end = all.size();
    baresa::fuzz::write_bytes(path, data + at, end - at);
    at = end + sep.size();
  }
  baresa::fuzz::expect_input_error_only([&] {
    const baresa::LatentModel m = baresa::LatentModel::load(dir);
    (void)m.decode(Eigen::VectorXd::Zero(m.code_size()));
  });
  return 0;
}
