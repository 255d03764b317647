#pragma once
// The cells of an evaluation run, kept in OUT/cells so that a run that is killed resumes where
// it stopped. A cell is one result of the report (a registration of one scan by one method, one
// path of one window by one method, ...); it is stored as OUT/cells/<key>.json, written
// atomically (write_file_atomically) the moment it is finished:
//   {"key": KEY, "inputs": RUN_INPUTS, "result": {...}}
// RUN_INPUTS fingerprints everything a cell's numbers depend on: the protocol (every seed and
// option), the metric options, the model (its fingerprint) and baresa's version. A rerun with the
// same inputs reuses a stored cell (the same numbers bit for bit: doubles are written with 17
// significant digits); a cell whose inputs differ is computed again and overwritten. Failed
// cells are stored too (their failure is their result), so a rerun neither drops nor retries
// them silently.
#include <baresa/core/error.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/eval/protocol.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace baresa::eval {

class CellStore {
 public:
  CellStore() = default;  // disabled: finds nothing, stores nothing
  CellStore(std::string dir, nlohmann::json run_inputs);

  bool enabled() const { return !dir_.empty(); }
  // The stored result of `key` when its inputs equal this run's, else nullopt.
  std::optional<nlohmann::json> find(const std::string& key);
  void store(const std::string& key, const nlohmann::json& result);
  // Either the stored result (*reused = true) or compute()'s, stored.
  template <class F>
  nlohmann::json get(const std::string& key, F&& compute, bool* reused = nullptr) {
    if (auto r = find(key)) {
      if (reused) *reused = true;
      return *r;
    }
    if (reused) *reused = false;
    nlohmann::json r = compute();
    store(key, r);
    return r;
  }
  int reused() const { return reused_; }
  int computed() const { return computed_; }
  const nlohmann::json& run_inputs() const { return inputs_; }

 private:
  std::string path(const std::string& key) const;
  std::string dir_;
  nlohmann::json inputs_;
  int reused_ = 0, computed_ = 0;
};

// The cell `key` of a method on one input: stored (store may be null: nothing is kept), or
// computed. A method that fails on its input (an Error) gives the cell {"failure": what}, kept
// like any result; a DeviceError is the device, not the method, and stops the run.
template <class F>
nlohmann::json method_cell(CellStore* store, const std::string& key, F&& compute) {
  auto guarded = [&]() -> nlohmann::json {
    try {
      return compute();
    } catch (const DeviceError&) {
      throw;
    } catch (const Error& e) {
      return {{"failure", e.what()}};
    }
  };
  return store ? store->get(key, guarded) : guarded();
}

// A file name for a key: letters, digits, '-', '_' and '.' kept, everything else '_', with a
// 64-bit FNV-1a hash of the whole key appended (two keys never share a file).
std::string cell_file_name(const std::string& key);

// Vertices as a flat JSON array of doubles (rows x 3), and back.
nlohmann::json vertices_json(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V);
Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices_from_json(const nlohmann::json& j);

// The protocol and metric options as report.json writes them (every seed and option).
nlohmann::json protocol_json(const EvalProtocol& protocol, const CompareOptions& metrics);
// baresa's version, as report.json records it.
std::string machine_version();

}  // namespace baresa::eval
