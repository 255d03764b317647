#include <baresa/model/registration_folder.hpp>

#include <baresa/model/batch_files.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/output_folder.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <chrono>
#include <set>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

namespace baresa {

namespace fs = std::filesystem;
using nlohmann::json;

std::string numbered_file_name(int i, const char* prefix, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%03d.%s", prefix, i, ext);
  return name;
}

json write_registration_folder(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                               const RegistrationOptions& options, const LatentContext& context, const Mesh& scan,
                               const std::string& scan_path, const std::string& model_path, bool png,
                               const json& extra) {
  const fs::path d(dir);
  json files = json::array();
  const Mesh registered = r.registered_in_scan_frame();
  write_mesh((d / "registered.obj").string(), registered);
  files.push_back("registered.obj");
  write_code((d / "code.npy").string(), r.code);
  files.push_back("code.npy");
  if (r.refinement) {
    write_mesh((d / "refined.obj").string(), r.refined_in_scan_frame());
    files.push_back("refined.obj");
  }
  const SimilarityTransform back = r.scan_to_model.inverse();
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.obj", i);
    write_mesh((d / name).string(), Mesh{back.apply(r.vertices[i]), r.faces});
    files.push_back(name);
  }
  if (png) {
    // Left: the scan coloured by each vertex's distance to the registered body's surface (what
    // the unexplained-scan check measures: a limb the body does not explain shows yellow); right:
    // the registration coloured by each vertex's distance to the scan surface. Millimetres of
    // the model's frame, one colour bar (0 .. half the largest distance, at least 5 mm). The
    // distances between the two meshes, not to any truth: a body facing the wrong way can
    // still lie close to the scan's surface, so the title carries the result's warnings.
    const Mesh scan_m{r.scan_to_model.apply(scan.V), scan.F};
    const Eigen::VectorXd mm = 1e3 * distances_to_surface(r.vertices.back(), scan_m);
    const Eigen::VectorXd scan_mm = 1e3 * distances_to_surface(scan_m.V, r.registered());
    RenderOptions ro;
    ro.width = 900;
    ro.height = 600;
    ro.view = "front";
    ro.colorbar = true;
    ro.colorbar_label = "distance to the other mesh, mm";
    const double largest = std::max(mm.size() ? mm.maxCoeff() : 0.0, scan_mm.size() ? scan_mm.maxCoeff() : 0.0);
    const double hi = std::max(5.0, largest > 0 ? largest * 0.5 : 10.0);
    ro.colorbar_range = {0.0, hi};
    char title[512];
    std::snprintf(title, sizeof title, "%s: mean distance to the scan %.1f mm; %.1f %% of the scan farther than %.0f mm%s",
                  fs::path(scan_path).filename().string().c_str(), mm.size() ? mm.mean() : 0.0,
                  100.0 * r.unexplained.fraction, 1e3 * r.unexplained.distance,
                  r.warnings.empty() ? "" : " - WARNING: see result.json");
    ro.title = title;
    ro.column_labels = {"scan (colour: distance to the body)", "registration (colour: distance to the scan)"};
    write_png((d / "compare.png").string(),
              render({scan, registered}, ro, {colormap(scan_mm, 0.0, hi), colormap(mm, 0.0, hi)}));
    files.push_back("compare.png");
  }
  json doc = {{"scan", scan_path}, {"model", model_path}};
  doc.update(registration_report_json(model, r, options, context, scan));
  doc.update(extra);
  files.push_back("result.json");
  doc["files"] = files;
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  return doc;
}

std::vector<batch::Item> collect_scans(const std::vector<std::string>& inputs) {
  return batch::collect(inputs, {".obj", ".ply"}, "_registration");
}

BatchOutcome register_batch_item(const LatentModel& model, const LatentContext& context, const batch::Item& item,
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
    o.result = write_registration_folder(folder.staging(), model, r, ro, context, scan, item.input, model_path, png);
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

std::vector<BatchOutcome> check_batch_scans(const LatentModel& model, const std::vector<batch::Item>& items,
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

BatchRun register_batch(const LatentModel& model, const std::vector<batch::Item>& items, const batch::Shard& shard,
                        const std::string& out_dir, const RegistrationOptions& options,
                        const std::string& model_path, bool png,
                        const std::function<void(const BatchOutcome&)>& on_outcome) {
  check_registration_options(options);
  check_output_directory(out_dir);
  batch::open_folder(out_dir, "register", model.fingerprint(), json::object({{"model", model_path}}));
  const LatentContext context = make_latent_context(model, options.h2_compute);
  const auto t0 = std::chrono::steady_clock::now();
  BatchRun run;
  run.device = context.device;
  std::set<std::string> unreadable;
  for (const BatchOutcome& o : check_batch_scans(model, items, shard, out_dir, options.alignment)) {
    ++run.failed;
    unreadable.insert(o.name);
    if (on_outcome) on_outcome(o);
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!shard.owns(i) || unreadable.count(items[i].name)) continue;
    progress("register: scan " + std::to_string(i + 1) + "/" + std::to_string(items.size()) + " " + items[i].name);
    const BatchOutcome o = register_batch_item(model, context, items[i], out_dir, options, model_path, png);
    if (o.status == "done") ++run.done;
    else if (o.status == "failed") ++run.failed;
    else ++run.skipped;
    if (on_outcome) on_outcome(o);
  }
  run.summary = write_batch_summary(out_dir, items);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

json write_batch_summary(const std::string& out_dir, const std::vector<batch::Item>& items) {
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
      failed += status == "failed" || status == "unreadable";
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

}  // namespace baresa
