#include <baresa/core/error.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/code_files.hpp>
#include <fstream>

namespace baresa {
namespace {

Eigen::VectorXd one_code(const NpyArray& a, const std::string& name, int code_size) {
  const bool ok = (a.shape.size() == 1 && a.shape[0] == code_size) ||
                  (a.shape.size() == 2 && a.shape[0] == 1 && a.shape[1] == code_size);
  if (!ok) throw InputError(name + ": expected a code of " + std::to_string(code_size) + " entries");
  Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(a.data.data(), code_size);
  if (!c.allFinite()) throw InputError(name + ": non-finite code entry");
  return c;
}

std::vector<Eigen::VectorXd> codes(const NpyArray& a, const std::string& name, int code_size) {
  if (a.shape.size() != 2 || a.shape[1] != code_size || a.shape[0] < 1)
    throw InputError(name + ": expected codes of shape (K, " + std::to_string(code_size) + ")");
  std::vector<Eigen::VectorXd> out;
  for (std::int64_t k = 0; k < a.shape[0]; ++k) {
    Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(a.data.data() + k * a.shape[1], a.shape[1]);
    if (!c.allFinite()) throw InputError(name + ": non-finite code entry in row " + std::to_string(k));
    out.push_back(c);
  }
  return out;
}

}  // namespace

Eigen::VectorXd read_code_npy(const std::string& path, int code_size) {
  return one_code(read_npy(path), path, code_size);
}
std::vector<Eigen::VectorXd> read_codes_npy(const std::string& path, int code_size) {
  return codes(read_npy(path), path, code_size);
}
Eigen::VectorXd read_code_npy(std::istream& in, const std::string& name, int code_size) {
  return one_code(read_npy(in, name), name, code_size);
}
std::vector<Eigen::VectorXd> read_codes_npy(std::istream& in, const std::string& name, int code_size) {
  return codes(read_npy(in, name), name, code_size);
}

}  // namespace baresa
