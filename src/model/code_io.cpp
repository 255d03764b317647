#include <baresa/model/code_files.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/code_io.hpp>
#include <algorithm>
#include <filesystem>

namespace baresa {

namespace fs = std::filesystem;

// The fuzzed readers of model/code_files.hpp, at the model's code size.
Eigen::VectorXd read_code(const std::string& path, const LatentModel& model) {
  return read_code_npy(path, model.code_size());
}

std::vector<Eigen::VectorXd> read_codes(const std::string& path, const LatentModel& model) {
  return read_codes_npy(path, model.code_size());
}

void write_code(const std::string& path, const Eigen::VectorXd& code) {
  NpyArray a;
  a.shape = {static_cast<std::int64_t>(code.size())};
  a.data.assign(code.data(), code.data() + code.size());
  write_npy(path, a);
}

void write_codes(const std::string& path, const std::vector<Eigen::VectorXd>& codes) {
  NpyArray a;
  a.shape = {static_cast<std::int64_t>(codes.size()), codes.empty() ? 0 : static_cast<std::int64_t>(codes[0].size())};
  for (const auto& c : codes) a.data.insert(a.data.end(), c.data(), c.data() + c.size());
  write_npy(path, a);
}

bool is_code_path(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) return true;
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".npy";
}

Eigen::VectorXd code_from_path(const std::string& path, const LatentModel& model) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const std::string c = (fs::path(path) / "code.npy").string();
    if (!fs::exists(c, ec)) throw InputError(path + ": folder without code.npy (not a registration)");
    return read_code(c, model);
  }
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  return read_code(path, model);
}

}  // namespace baresa
