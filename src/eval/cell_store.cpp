// The resumable cell store of `baresa eval` (cell_store.hpp).
#include "eval/cell_store.hpp"

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace baresa::eval {

std::string cell_file_name(const std::string& key) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::string name;
  for (char c : key)
    name += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  if (name.size() > 120) name.resize(120);
  char buf[24];
  std::snprintf(buf, sizeof buf, "-%016llx", static_cast<unsigned long long>(h));
  return name + buf + ".json";
}

CellStore::CellStore(std::string dir, nlohmann::json run_inputs)
    : dir_(std::move(dir)), inputs_(std::move(run_inputs)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw InputError(dir_ + ": cannot create the cell folder: " + ec.message());
}

std::string CellStore::path(const std::string& key) const { return dir_ + "/" + cell_file_name(key); }

std::optional<nlohmann::json> CellStore::find(const std::string& key) {
  if (!enabled()) return std::nullopt;
  std::ifstream in(path(key));
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  // A file that does not parse (it cannot be half-written, but may be foreign) is recomputed.
  const nlohmann::json j = nlohmann::json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("key") || !j.contains("inputs") ||
      !j.contains("result") || j["key"] != key || j["inputs"] != inputs_)
    return std::nullopt;
  ++reused_;
  return j["result"];
}

void CellStore::store(const std::string& key, const nlohmann::json& result) {
  ++computed_;
  if (!enabled()) return;
  const nlohmann::json j = {{"key", key}, {"inputs", inputs_}, {"result", result}};
  write_file_atomically(path(key), j.dump() + "\n");
}

nlohmann::json vertices_json(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V) {
  return std::vector<double>(V.data(), V.data() + V.size());
}

Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices_from_json(const nlohmann::json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> V(static_cast<Eigen::Index>(v.size() / 3), 3);
  for (size_t i = 0; i < v.size(); ++i) V.data()[i] = v[i];
  return V;
}

}  // namespace baresa::eval
