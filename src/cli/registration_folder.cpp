#include <baresa/model/batch_files.hpp>
#include "cli/registration_folder.hpp"

#include <baresa/model/registration_folder.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli/output_folder.hpp"

namespace baresa::cli {

namespace fs = std::filesystem;
using nlohmann::json;

std::string strip_name(int i, const char* prefix, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%03d.%s", prefix, i, ext);
  return name;
}

json write_registration(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                        const RegistrationOptions& options, const LatentContext& context, const Mesh& scan,
                        const std::string& scan_path, const std::string& model_path, bool png,
                        const json& extra) {
  return json::parse(write_registration_folder(dir, model, r, options, context, scan, scan_path, model_path, png,
                                               extra.dump()));
}

std::vector<batch::Item> collect_scans(const std::vector<std::string>& inputs) {
  return batch::collect(inputs, {".obj", ".ply"}, "_registration");
}

BatchOutcome register_one(const LatentModel& model, const LatentContext& context, const batch::Item& item,
                          const std::string& out_dir, const RegistrationOptions& options,
                          const std::string& model_path, bool png) {
  BatchOutcome o;
  o.name = item.name;
  const fs::path dir = fs::path(out_dir) / item.name;
  const fs::path result = dir / "result.json";
  if (fs::exists(result)) {
    o.status = "skipped (finished)";
    return o;
  }
  std::string holder;
  const auto claim = batch::Claim::acquire((fs::path(out_dir) / (item.name + ".claim")).string(), &holder);
  if (!claim) {
    o.status = "skipped (claimed by " + holder + ")";
    return o;
  }
  if (fs::exists(result)) {  // finished between the check and the claim
    o.status = "skipped (finished)";
    return o;
  }
  try {
    const Mesh scan = read_scan(item.input, model, options.alignment);
    RegistrationOptions ro = options;
    ro.label = "register " + item.name;
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    // A folder left by a killed process (no result.json) is replaced.
    OutputFolder folder(dir.string(), true);
    o.result = write_registration(folder.staging(), model, r, ro, context, scan, item.input, model_path, png);
    folder.commit();
    batch::clear_failure(out_dir, item.name);
    o.status = "done";
  } catch (const InputError& e) {
    o.status = "failed";
    o.reason = e.what();
    batch::record_failure(out_dir, item.name, o.reason);
  }
  return o;
}

std::vector<BatchOutcome> check_scans(const LatentModel& model, const std::vector<batch::Item>& items,
                                      const batch::Shard& shard, const std::string& out_dir,
                                      PreAlignment alignment) {
  std::vector<BatchOutcome> failed;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!shard.owns(i) || fs::exists(fs::path(out_dir) / items[i].name / "result.json")) continue;
    try {
      read_scan(items[i].input, model, alignment);
    } catch (const InputError& e) {
      BatchOutcome o;
      o.name = items[i].name;
      o.status = "failed";
      o.reason = e.what();
      batch::record_failure(out_dir, o.name, o.reason);
      failed.push_back(std::move(o));
    }
  }
  return failed;
}

json write_summary(const std::string& out_dir, const std::vector<batch::Item>& items) {
  json rows = json::array();
  std::ostringstream csv;
  const char* figures[] = {"pose_dims", "shape_dims", "energy", "varifold", "sqrt_varifold", "chamfer", "seconds"};
  csv << "name,scan,status,reason";
  for (const char* k : figures) csv << "," << k;
  csv << "\n";
  auto csv_field = [](std::string s) {  // RFC 4180: quote, double the quotes
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
    return q + "\"";
  };
  int done = 0, failed = 0;
  for (const auto& s : batch::statuses(out_dir, items)) {
    json row = {{"name", s.name}, {"scan", s.input}, {"status", s.status}};
    if (!s.reason.empty()) row["reason"] = s.reason;
    std::string status = s.status, reason = s.reason;
    if (s.status == "done") {
      try {
        parse_result_record(s.result_json, (fs::path(out_dir) / s.name / "result.json").string());
      } catch (const InputError& e) {
        status = "unreadable";
        reason = e.what();
        row["status"] = status;
        row["reason"] = reason;
      }
    }
    csv << csv_field(s.name) << "," << csv_field(s.input) << "," << status << "," << csv_field(reason);
    if (status == "done") {
      ++done;
      const json doc = json::parse(s.result_json);
      for (const char* k : figures) {
        row[k] = doc.value(k, json());
        csv << "," << (doc.contains(k) ? doc[k].dump() : "");
      }
    } else {
      failed += s.status == "failed";
      for (std::size_t k = 0; k < std::size(figures); ++k) csv << ",";
    }
    csv << "\n";
    rows.push_back(row);
  }
  json summary = {{"scans", items.size()}, {"done", done}, {"failed", failed}, {"rows", rows}};
  write_file_atomically((fs::path(out_dir) / "summary.csv").string(), csv.str());
  write_file_atomically((fs::path(out_dir) / "summary.json").string(), summary.dump(2) + "\n");
  return summary;
}

}  // namespace baresa::cli
