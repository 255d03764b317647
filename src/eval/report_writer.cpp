// report.md, report.json and the figures of `baresa eval`.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/eval/line_chart.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/render/image.hpp>
#include <baresa/render/render.hpp>

#include "eval/cell_store.hpp"
#include "eval/report_json.hpp"
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace baresa::eval {
namespace {

std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

nlohmann::json to_json(const MetricValues& m) { return metrics_json(m); }

}  // namespace

nlohmann::json protocol_json(const EvalProtocol& p, const CompareOptions& c) {
  return {{"name", p.name},
          {"body", p.body},
          {"mannequin_resolution", p.mannequin_resolution},
          {"identities", p.identities},
          {"identity_seed", p.identity_seed},
          {"shape_limit", p.shape_limit},
          {"motions", p.motions},
          {"window", p.window},
          {"stride", p.stride},
          {"fps", 60},
          {"scan", {{"voxel", p.scan.voxel},
                    {"noise", p.scan.noise},
                    {"holes", p.scan.holes},
                    {"hole_radius", p.scan.hole_radius},
                    {"partial", "every third scan, 4 cameras"},
                    {"seed", "scan_seed + scan index"}}},
          {"scan_seed", p.scan_seed},
          {"full_size", p.full_size},
          {"unseen_poses", p.unseen_poses},
          {"unseen_seed", p.unseen_seed},
          {"window_scans", p.window_scans},
          {"window_scan_seed", p.window_scan_seed},
          {"window_scan_sequences", p.window_scan_sequences},
          {"transfer", p.transfer},
          {"generation", {{"count", p.generation_count},
                          {"steps", p.generation_steps},
                          {"geodesic_iterations", p.generation_geodesic_iterations},
                          {"seed", p.generation_seed}}},
          {"match_schedule", p.match_schedule},
          {"match_iterations", p.match_iterations},
          {"geodesic_iterations", p.geodesic_iterations},
          {"latent_schedule", p.latent_schedule},
          {"training", {{"identities", p.train_identities},
                        {"seed", p.train_seed},
                        {"shape_seed", p.train_shape_seed},
                        {"motions", "train split"},
                        {"frames_per_motion", p.train_frames},
                        {"random_motions", p.train_random_motions},
                        {"motion_seed", p.train_motion_seed},
                        {"pose_dims", p.pose_dims},
                        {"shape_dims", p.shape_dims},
                        {"max_samples", p.train_max_samples}}},
          {"metrics", {{"samples", c.surface.samples},
                       {"sample_seed", c.surface.seed},
                       {"sigma", c.sigma},
                       {"varifold", c.dense ? "dense" : "truncated at 4.01 sigma"}}}};
}

namespace {

void write_text(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
}

std::string mm(const nlohmann::json& v) { return v.is_number() ? fmt(1e3 * v.get<double>(), "%.1f") : "n/a"; }
std::string num(const nlohmann::json& v) { return v.is_number() ? fmt(v.get<double>()) : "n/a"; }
// j[group][key], or null where the group is null (a mean over no common input: every window of
// that method failed), so that such a row prints "n/a" instead of stopping the report.
nlohmann::json at(const nlohmann::json& j, const char* group, const char* key) {
  const auto g = j.find(group);
  if (g == j.end() || !g->is_object()) return nullptr;
  const auto v = g->find(key);
  return v == g->end() ? nlohmann::json(nullptr) : *v;
}

// The (task, input) pairs a table has, in the report's order.
std::vector<std::pair<std::string, std::string>> task_inputs(const SequenceTable& t) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string input : {"ground truth", "scans"})
    for (const std::string task : {"interpolation", "extrapolation"})
      for (const auto& r : t.results)
        if (r.task == task && r.input == input) {
          out.emplace_back(task, input);
          break;
        }
  return out;
}
std::vector<std::string> methods_with(const SequenceTable& t, const std::string& task,
                                      const std::string& input) {
  std::vector<std::string> out;
  for (const auto& m : t.methods)
    for (const auto& r : t.results)
      if (r.method == m && r.task == task && r.input == input) {
        out.push_back(m);
        break;
      }
  return out;
}

// The markdown tables shared by report.md and the README block, from report.json.
std::string table1_md(const nlohmann::json& j) {
  std::ostringstream md;
  for (const auto& entry : j["table1"]["means"]) {
    const auto& means = entry["methods"];
    md << "\n**" << entry["set"].get<std::string>() << "** (mean over the scans every method registered)\n\n"
       << "| method | vertex error (mm) | Chamfer to the scan (mm) | sqrt varifold | Hausdorff (mm) | "
          "seconds | scans | failed |\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& m : means)
      md << "| " << m["method"].get<std::string>() << " | " << mm(at(m, "mean", "vertex_error")) << " | "
         << mm(at(m, "mean", "chamfer")) << " | " << num(at(m, "mean", "sqrt_varifold")) << " | "
         << mm(at(m, "mean", "hausdorff")) << " | " << fmt(m["seconds"].get<double>(), "%.1f") << " | "
         << m["scans"].get<int>() << " | " << m["failed"].get<int>() << " |\n";
  }
  return md.str();
}
std::string table2_md(const nlohmann::json& j) {
  std::ostringstream md;
  md << "\n| task | from | method | Chamfer, paper (mm) | Chamfer, strict (mm) | Hausdorff, strict (mm) | "
        "sqrt varifold, strict | vertex error, strict (mm) | windows | failed |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : j["table2"]["means"])
    md << "| " << m["task"].get<std::string>() << " | " << m["input"].get<std::string>() << " | "
       << m["method"].get<std::string>() << " | " << mm(at(m, "paper", "chamfer")) << " | "
       << mm(at(m, "strict", "chamfer")) << " | " << mm(at(m, "strict", "hausdorff")) << " | "
       << num(at(m, "strict", "sqrt_varifold")) << " | " << mm(at(m, "strict", "vertex_error")) << " | "
       << m["sequences"].get<int>() << " | " << m["failed"].get<int>() << " |\n";
  return md.str();
}
std::string table4_md(const nlohmann::json& j) {
  std::ostringstream md;
  md << "\n| task | from | method | Hausdorff (mm) | Chamfer (mm) | sqrt varifold | vertex error (mm) | "
        "windows | failed |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : j["table4"]["rows"])
    md << "| " << r["task"].get<std::string>() << " | " << r["input"].get<std::string>() << " | "
       << r["method"].get<std::string>() << " | " << mm(at(r, "mean", "hausdorff")) << " | "
       << mm(at(r, "mean", "chamfer")) << " | " << num(at(r, "mean", "sqrt_varifold")) << " | "
       << mm(at(r, "mean", "vertex_error")) << " | " << r["sequences"].get<int>() << " | "
       << r["failed"].get<int>() << " |\n";
  return md.str();
}
// A figure row's name: the scan's label (motion, identity and frame, or the unseen pose),
// "(partial)" for a partial scan.
// An unseen pose's heading is left out (a vertical band of one row holds about 40 characters).
std::string scan_row_label(const EvalScan& scan) {
  const std::string label = scan.label.substr(0, scan.label.find(", heading"));
  return label + (scan.kind.rfind("partial", 0) == 0 ? " (partial)" : "");
}
// The error maps' fixed colour range (mm).
constexpr double kErrorMapRangeMm = 20.0;
// Per-vertex distance of a registration to its truth in mm (NaN, drawn grey, where the
// vertex counts differ).
Eigen::VectorXd registration_error_mm(const Mesh& registration, const Mesh& truth) {
  if (registration.V.rows() != truth.V.rows())
    return Eigen::VectorXd::Constant(registration.V.rows(), std::numeric_limits<double>::quiet_NaN());
  return 1e3 * (registration.V - truth.V).rowwise().norm();
}
// Seconds of computation summed over the run's cells (Table 3's totals): a resumed run's own
// time covers only the cells it computed.
double cells_seconds(const nlohmann::json& j) {
  double total = 0.0;
  for (const auto& r : j["table3"]) total += r["total_seconds"].get<double>();
  return total;
}
std::string status_line(const nlohmann::json& j) {
  const size_t failed = j["failed"].size();
  return failed == 0 ? "Every cell filled (" + std::to_string(j["cells"].get<int>()) + " cells)."
                     : "**" + std::to_string(failed) + " of " + std::to_string(j["cells"].get<int>()) +
                           " cells failed** (listed under \"Failed cells\"; eval exited with status 3).";
}

// The scans the registration figures show: the first three kept scans every method registered.
std::vector<int> shown_scans(const Report& rep, const EvalData& data) {
  std::vector<int> shown;
  for (size_t s = 0; s < data.scans.size() && shown.size() < 3; ++s) {
    int kept = 0;
    for (const auto& r : rep.table1.results) kept += r.scan == static_cast<int>(s) && r.registration.has_value();
    if (kept > 0 && kept == static_cast<int>(rep.table1.methods.size())) shown.push_back(static_cast<int>(s));
  }
  return shown;
}

// figures/registrations.png: per shown scan, its truth, the scan and every method's registration.
void write_registrations_figure(const std::string& dir, const Report& rep, const EvalData& data,
                                const std::vector<int>& shown) {
  std::vector<Mesh> meshes;
  for (int s : shown) {
    meshes.push_back(data.scans[s].truth);
    meshes.push_back(data.scans[s].scan);
    for (const auto& r : rep.table1.results)
      if (r.scan == s) meshes.push_back(*r.registration);
  }
  RenderOptions ro;
  ro.columns = 2 + static_cast<int>(rep.table1.methods.size());
  ro.width = 220 * ro.columns;
  ro.height = 300 * static_cast<int>(shown.size()) + 60;
  ro.title = "registrations beside their scans and the ground truth";
  ro.column_labels = {"truth", "scan"};  // every shown scan was registered by every method
  for (const auto& m : rep.table1.methods) ro.column_labels.push_back(m);
  for (int s : shown) ro.row_labels.push_back(scan_row_label(data.scans[s]));
  write_png(dir + "/figures/registrations.png", render(meshes, ro));
}

// figures/error_maps.png: each registered vertex's error to its truth (template connectivity
// both), on one fixed range for every scan (clipped at the top), so a good scan is not all blue
// beside a bad one.
void write_error_maps_figure(const std::string& dir, const Report& rep, const EvalData& data,
                             const std::vector<int>& shown) {
  std::vector<Mesh> regs;
  std::vector<VertexColors> colors;
  std::vector<std::string> cells;
  for (int s : shown)
    for (const auto& r : rep.table1.results)
      if (r.scan == s) {
        regs.push_back(*r.registration);
        const Eigen::VectorXd mm = registration_error_mm(*r.registration, data.scans[s].truth);
        colors.push_back(colormap(mm, 0.0, kErrorMapRangeMm));
        char text[64];
        std::snprintf(text, sizeof text, "mean %.1f mm", mm.size() ? mm.mean() : 0.0);
        cells.push_back(text);
      }
  RenderOptions eo;
  eo.columns = static_cast<int>(rep.table1.methods.size());
  eo.width = 240 * eo.columns + 160;
  eo.height = 300 * static_cast<int>(shown.size()) + 60;
  eo.colorbar = true;
  eo.colorbar_range = {0.0, kErrorMapRangeMm};
  char bar[96];
  std::snprintf(bar, sizeof bar, "error to the truth, mm (clipped at %g)", kErrorMapRangeMm);
  eo.colorbar_label = bar;
  eo.title = "registrations coloured by each vertex's error to the truth";
  eo.column_labels = rep.table1.methods;
  eo.cell_labels = cells;
  for (int s : shown) eo.row_labels.push_back(scan_row_label(data.scans[s]));
  write_png(dir + "/figures/error_maps.png", render(regs, eo, colors));
}

// One error-against-time chart: per method, the mean of `metric` at each window position over
// the ground-truth windows every method of the task succeeded on.
LineChart error_time_chart(const Report& rep, const std::string& task, const std::string& metric) {
  const auto ms = methods_with(rep.table2, task, "ground truth");
  std::map<int, int> ok;
  for (const auto& r : rep.table2.results)
    if (r.task == task && r.input == "ground truth" && r.failure.empty()) ++ok[r.sequence];
  LineChart chart;
  chart.title = task + ": " + (metric == "chamfer" ? "Chamfer (m)" : "sqrt varifold") +
                " against the ground truth, mean over windows";
  chart.x_label = "window position k (frame = start + k * stride)";
  chart.y_label = metric == "chamfer" ? "Chamfer distance (m)" : "sqrt(D) at 0.025 m";
  for (const auto& m : ms) {
    std::map<int, std::pair<double, int>> acc;
    for (const auto& r : rep.table2.results)
      if (r.task == task && r.input == "ground truth" && r.method == m && r.failure.empty() &&
          ok[r.sequence] == static_cast<int>(ms.size()))
        for (size_t k = 0; k < r.per_frame.size(); ++k) {
          auto& a = acc[static_cast<int>(k)];
          a.first += metric == "chamfer" ? r.per_frame[k].chamfer : r.per_frame[k].sqrt_varifold;
          ++a.second;
        }
    ChartSeries s;
    s.name = m;
    for (const auto& [k, a] : acc) {
      s.x.push_back(k);
      s.y.push_back(a.first / a.second);
    }
    if (!s.x.empty()) chart.series.push_back(s);
  }
  return chart;
}

// Every figure of the report, written under dir/figures; returns their paths relative to dir.
std::vector<std::string> write_figures(const std::string& dir, const Report& rep, const EvalData& data) {
  std::vector<std::string> figures;
  // Registrations beside scans, error maps (the kept scans every method registered).
  const std::vector<int> shown = shown_scans(rep, data);
  if (!shown.empty()) {
    write_registrations_figure(dir, rep, data, shown);
    figures.push_back("figures/registrations.png");
    write_error_maps_figure(dir, rep, data, shown);
    figures.push_back("figures/error_maps.png");
  }
  // Error against time along the paths (ground-truth inputs, common windows).
  for (const std::string task : {"interpolation", "extrapolation"})
    for (const auto& metric : {std::string("chamfer"), std::string("sqrt_varifold")}) {
      LineChart chart = error_time_chart(rep, task, metric);
      if (chart.series.empty()) continue;
      chart.width = 760;
      const std::string name = "figures/" + task + "_" + metric + ".svg";
      write_text(dir + "/" + name, line_chart_svg(chart));
      figures.push_back(name);
    }
  return figures;
}

nlohmann::json failure_json(const std::string& failure) {
  return failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(failure);
}

nlohmann::json scans_json(const EvalData& data) {
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& s : data.scans)
    scans.push_back({{"label", s.label}, {"set", s.set}, {"kind", s.kind}, {"seed", s.seed},
                     {"vertices", s.scan.V.rows()}, {"faces", s.scan.F.rows()}});
  return scans;
}

// report.json's table1: every (scan, method) row and the means per scan set.
nlohmann::json table1_json(const Report& rep, const EvalData& data) {
  nlohmann::json t1 = nlohmann::json::array();
  for (const auto& r : rep.table1.results) {
    nlohmann::json row = to_json(r.metrics);
    row["scan"] = data.scans[r.scan].label;
    row["set"] = data.scans[r.scan].set;
    row["method"] = r.method;
    row["failure"] = failure_json(r.failure);
    row["seconds"] = r.seconds;
    row["check"] = self_check_json(r.check);
    t1.push_back(row);
  }
  nlohmann::json t1means = nlohmann::json::array();
  for (const std::string set : {"test motion", "unseen pose"}) {
    bool any = false;
    for (const auto& s : data.scans) any = any || s.set == set;
    if (!any) continue;
    nlohmann::json ms = nlohmann::json::array();
    for (const auto& m : registration_means(data, rep.table1, set))
      ms.push_back({{"method", m.method}, {"mean", to_json(m.mean)}, {"seconds", m.seconds},
                    {"scans", m.scans}, {"failed", m.failed}, {"warned", m.warned}});
    t1means.push_back({{"set", set == "test motion" ? "scans of test-motion frames" : "scans in unseen poses"},
                       {"methods", ms}});
  }
  return {{"methods", rep.table1.methods}, {"rows", t1}, {"means", t1means}};
}

// report.json's table2: every (window, task, input, method) row with its frames, and the means.
nlohmann::json table2_json(const Report& rep, const EvalData& data) {
  nlohmann::json t2 = nlohmann::json::array();
  for (const auto& r : rep.table2.results) {
    nlohmann::json frames = nlohmann::json::array();
    for (size_t k = 0; k < r.per_frame.size(); ++k) {
      nlohmann::json f = to_json(r.per_frame[k]);
      f["k"] = k;
      f["frame"] = data.sequences[r.sequence].frames[k];
      frames.push_back(f);
    }
    t2.push_back({{"motion", data.sequences[r.sequence].motion},
                  {"identity", data.sequences[r.sequence].identity},
                  {"task", r.task}, {"input", r.input}, {"method", r.method},
                  {"failure", failure_json(r.failure)},
                  {"seconds", r.seconds}, {"strict", to_json(r.mean)}, {"paper", to_json(r.paper)},
                  {"frames", frames}});
  }
  nlohmann::json t2means = nlohmann::json::array();
  for (const auto& [task, input] : task_inputs(rep.table2)) {
    const auto ms = methods_with(rep.table2, task, input);
    for (const auto& m : ms) {
      int n = 0;
      const auto strict = sequence_mean(data, rep.table2, task, m, {}, input, ms, false, &n);
      const auto paper = sequence_mean(data, rep.table2, task, m, {}, input, ms, true);
      t2means.push_back({{"task", task}, {"input", input}, {"method", m}, {"sequences", n},
                         {"failed", sequence_failures(rep.table2, task, input, m)},
                         {"strict", strict ? to_json(*strict) : nlohmann::json(nullptr)},
                         {"paper", paper ? to_json(*paper) : nlohmann::json(nullptr)}});
    }
  }
  return {{"methods", rep.table2.methods}, {"rows", t2}, {"means", t2means},
          {"strict_positions", "interpolation 1..N-2, extrapolation 2..N-1"},
          {"paper_positions", "0..N-1"}};
}

// report.json's table3, table4, transfer and generation (when run) entries, set in j.
void timing_transfer_generation_json(const Report& rep, const EvalData& data, nlohmann::json& j) {
  nlohmann::json t3 = nlohmann::json::array();
  for (const auto& r : rep.table3)
    t3.push_back({{"task", r.task}, {"method", r.method}, {"count", r.count},
                  {"mean_seconds", r.mean_seconds}, {"total_seconds", r.total_seconds},
                  {"paper_gpu", r.paper}});
  j["table3"] = t3;
  nlohmann::json t4 = nlohmann::json::array();
  for (const auto& r : rep.table4)
    t4.push_back({{"task", r.task}, {"input", r.input}, {"method", r.method}, {"mean", to_json(r.mean)},
                  {"sequences", r.sequences}, {"failed", r.failed}});
  j["table4"] = {{"methods", rep.table4_methods}, {"rows", t4}};
  nlohmann::json tr = nlohmann::json::array();
  for (const auto& r : rep.transfer)
    tr.push_back({{"motion", data.sequences[r.sequence].motion}, {"method", r.method},
                  {"failure", failure_json(r.failure)},
                  {"mean", to_json(r.mean)}});
  j["transfer"] = tr;
  if (rep.generation) {
    const GenerationSummary& g = *rep.generation;
    j["generation"] = {{"requested", g.requested}, {"generated", g.generated},
                       {"failure", failure_json(g.failure)},
                       {"fitted_codes", g.fitted_codes}, {"nearest_fit", g.nearest_fit},
                       {"residual", g.residual}, {"seconds", g.seconds}};
  }
}

// The whole of report.json.
nlohmann::json report_json(const Report& rep, const EvalData& data, const std::vector<std::string>& failed,
                           const std::vector<std::string>& figures) {
  int cells = static_cast<int>(rep.table1.results.size() + rep.table2.results.size() + rep.transfer.size()) +
              (rep.generation ? 1 : 0);
  nlohmann::json j;
  j["format"] = "baresa-eval-report";
  j["version"] = 2;
  j["command"] = rep.command;
  j["model"] = rep.model;
  j["protocol"] = protocol_json(rep.protocol, rep.metrics);
  j["machine"] = {{"cpu", rep.machine.cpu},   {"cores", rep.machine.cores},
                  {"os", rep.machine.os},     {"device", rep.machine.device},
                  {"compiler", rep.machine.compiler}, {"baresa_version", rep.machine.version}};
  j["seconds"] = rep.seconds;
  j["stages"] = rep.stages;
  j["cells"] = cells;
  j["failed"] = failed;
  j["missing"] = rep.missing;
  j["figures"] = figures;
  j["scans"] = scans_json(data);
  j["table1"] = table1_json(rep, data);
  j["table2"] = table2_json(rep, data);
  timing_transfer_generation_json(rep, data, j);
  return j;
}

// report.md's "Protocol" section.
void protocol_md(std::ostringstream& md, const Report& rep, const EvalData& data) {
  const EvalProtocol& p = rep.protocol;
  md << "\n## Protocol\n\n"
     << "* body: `" << p.body << "`"
     << (p.body == "mannequin" ? " (built-in, " + std::to_string(p.mannequin_resolution) + " vertices)"
                               : p.full_size ? " (the full template)" : " (template_low connectivity)")
     << "; template " << data.template_mesh.V.rows() << " vertices\n"
     << "* held-out identities: " << p.identities << ", shape c ~ N(0,1) clamped to +-"
     << p.shape_limit << ", seed " << p.identity_seed << "\n"
     << "* test motions:";
  for (const auto& m : p.motions) md << " `" << m << "`";
  md << "; windows of N = " << p.window << " frames, " << p.stride
     << " frames apart at 60 fps, centred in each motion\n"
     << "* scans: re-meshed at " << p.scan.voxel << " m, normal noise " << p.scan.noise << " m, "
     << p.scan.holes << " holes of radius ~" << p.scan.hole_radius
     << " m; Table 1: the middle frame of every window (every third partial, 4 cameras; seed "
     << p.scan_seed << " + index) and " << p.unseen_poses
     << " unseen poses (fresh identities, one pose family each, random heading and position; seed "
     << p.unseen_seed << "); Table 2 from scans: window positions 0, 1 and N-1 of "
     << (p.window_scan_sequences > 0 ? "the first " + std::to_string(p.window_scan_sequences) + " window(s)"
                                     : std::string("every window"))
     << " (seed " << p.window_scan_seed << " + 3 window + slot)\n"
     << "* metrics: " << rep.metrics.surface.samples
     << " area-uniform surface samples per mesh (seed " << rep.metrics.surface.seed
     << "), exact point-to-triangle distances; varifold sigma " << rep.metrics.sigma
     << " m, k = (n.n')^2; vertex error = mean vertex distance to the ground truth\n"
     << "* Table 1 methods: BaRe-ESA latent fit (`register_scan`, "
     << (p.latent_schedule.empty() ? std::string("the model's own registration schedule, as `register` runs it")
                                   : "schedule `" + p.latent_schedule + "`")
     << ") and its vertex-space refinement (the same registration), vertex-space `match` (`"
     << p.match_schedule << "`"
     << (p.match_iterations > 0 ? ", " + std::to_string(p.match_iterations) + " iterations per stage" : "")
     << "), the model's floor (least-squares projection of the truth up to a rigid motion)\n"
     << "* Table 2: interpolation from window positions 0 and N-1, extrapolation from 0 and 1, "
        "given as ground-truth frames or as raw scans (latent methods: codes retrieved by the "
        "latent fit); the paper's protocol averages every window position, the strict one only "
        "the positions not given; H2 geodesic: " << p.geodesic_iterations << " L-BFGS iterations\n";
  md << "* latent model: " << rep.model << "; training (without --model): "
     << p.train_identities << " identities (seeds " << p.train_seed << ", " << p.train_shape_seed
     << ") performing the train split" << (p.train_frames > 0 ? " (first " +
        std::to_string(p.train_frames) + " frames of each motion)" : "")
     << (p.train_random_motions > 0 ? " and " + std::to_string(p.train_random_motions) +
        " random motions of the pose sampler (seed " + std::to_string(p.train_motion_seed) + ")" : "")
     << ", at most " << p.pose_dims << " pose and " << p.shape_dims << " shape dimensions, "
     << (p.train_max_samples > 0 ? std::to_string(p.train_max_samples) : std::string("train's default number of"))
     << " pose samples\n";
}

// report.md's "Table 1" section: the means and every (scan, method) row.
void table1_section_md(std::ostringstream& md, const nlohmann::json& j, const Report& rep,
                       const EvalData& data) {
  md << "\n## Table 1: registration of held-out scans\n\n"
     << "Vertex error (mean vertex distance) to the ground truth; Chamfer, sqrt(varifold) and "
        "Hausdorff to the scan. Means over the scans on which every method succeeded.\n"
     << table1_md(j);
  // Which registrations warned (their own check: register's warnings, unexplained part, retry).
  for (const auto& entry : j["table1"]["means"])
    for (const auto& m : entry["methods"])
      if (m.contains("warned") && m["warned"].get<int>() > 0)
        md << "\n" << m["method"].get<std::string>() << " warned on " << m["warned"].get<int>() << " of the "
           << entry["set"].get<std::string>() << " (the column \"own check\" below).\n";
  md << "\nPer scan (own check: what a latent registration says of itself, as `register` warns):\n\n"
     << "| scan | kind | method | vertex error (mm) | Chamfer (mm) | sqrt varifold | Hausdorff (mm) | seconds | own check |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rep.table1.results) {
    md << "| " << data.scans[r.scan].label << " | " << data.scans[r.scan].kind << " | " << r.method << " | ";
    if (!r.failure.empty()) md << "FAILED: " << r.failure << " | | | | | |\n";
    else
      md << (r.metrics.vertex_error ? fmt(1e3 * *r.metrics.vertex_error, "%.1f") : "n/a") << " | "
         << fmt(1e3 * r.metrics.chamfer, "%.1f") << " | " << fmt(r.metrics.sqrt_varifold) << " | "
         << fmt(1e3 * r.metrics.hausdorff, "%.1f") << " | " << fmt(r.seconds, "%.1f") << " | "
         << self_check_words(r.check) << " |\n";
  }
}

// report.md's "Table 2" section: the means and, per (task, input), the strict Chamfer per motion.
void table2_section_md(std::ostringstream& md, const nlohmann::json& j, const Report& rep,
                       const EvalData& data) {
  md << "\n## Table 2: interpolation and extrapolation\n\n"
     << "Against the ground-truth frames; means over the windows on which every method of the row's "
        "task and input succeeded.\n" << table2_md(j);
  for (const auto& [task, input] : task_inputs(rep.table2)) {
    const auto ms = methods_with(rep.table2, task, input);
    std::vector<std::string> motions = rep.protocol.motions;
    motions.push_back("");
    md << "\n### " << task << " from " << input << ", strict, per motion: Chamfer (mm)\n\n| motion |";
    for (const auto& m : ms) md << " " << m << " |";
    md << "\n|---|";
    for (size_t i = 0; i < ms.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& motion : motions) {
      md << "| " << (motion.empty() ? "**mean**" : motion) << " |";
      for (const auto& m : ms) {
        const auto v = sequence_mean(data, rep.table2, task, m, motion, input, ms);
        md << " " << (v ? fmt(1e3 * v->chamfer, "%.1f") : "n/a") << " |";
      }
      md << "\n";
    }
  }
}

// report.md's "Table 3" and "Table 4" sections.
void table3_table4_md(std::ostringstream& md, const nlohmann::json& j, const Report& rep) {
  md << "\n## Table 3: time per task\n\n"
     << "Machine: " << rep.machine.cpu << ", " << rep.machine.cores << " hardware threads, "
     << rep.machine.os << "; OpenCL device: " << rep.machine.device << "; baresa "
     << rep.machine.version << ", " << rep.machine.compiler
     << ". Wall-clock seconds. The paper's column: BaRe-ESA on a GeForce GTX 2070 GPU with an "
        "Intel 3.2 GHz CPU, D-FAUST (6,890 vertices), from its Table 3.\n\n"
     << "| task | method | count | mean s | total s | paper (GPU) |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rep.table3)
    md << "| " << r.task << " | " << r.method << " | " << r.count << " | "
       << fmt(r.mean_seconds, "%.2f") << " | " << fmt(r.total_seconds, "%.2f") << " | " << r.paper << " |\n";

  md << "\n## Table 4: BaRe-ESA against the linear model\n\n"
     << "Strict means of Table 2 over the windows on which both succeeded.\n" << table4_md(j);
}

// report.md's "Motion transfer" and (when run) "Random generation" sections.
void transfer_generation_md(std::ostringstream& md, const Report& rep, const EvalData& data) {
  md << "\n## Motion transfer\n\n"
     << "Each test motion of identity 0 carried onto another identity (alpha'_t = beta + alpha_t - "
        "alpha_0, codes by least squares), against that identity's own performance, window "
        "positions 1..N-1.\n\n| motion | method | vertex error (mm) | Chamfer (mm) |\n|---|---|---|---|\n";
  for (const auto& r : rep.transfer)
    md << "| " << data.sequences[r.sequence].motion << " | " << r.method << " | "
       << (r.failure.empty() ? (r.mean.vertex_error ? fmt(1e3 * *r.mean.vertex_error, "%.1f") : "n/a") +
                                   " | " + fmt(1e3 * r.mean.chamfer, "%.1f")
                             : "FAILED: " + r.failure + " |")
       << " |\n";
  if (rep.generation) {
    const GenerationSummary& g = *rep.generation;
    md << "\n## Random generation\n\n" << g.generated << " of " << g.requested
       << " bodies generated (mixtures fitted to " << g.fitted_codes << " retrieved codes) in "
       << fmt(g.seconds, "%.1f") << " s" << (g.failure.empty() ? "" : "; FAILED: " + g.failure) << ".\n";
    if (!g.nearest_fit.empty()) {
      md << "\n| body | distance to the nearest fitted body (mm) | largest shooting residual |\n|---|---|---|\n";
      for (size_t b = 0; b < g.nearest_fit.size(); ++b)
        md << "| " << b << " | " << fmt(1e3 * g.nearest_fit[b], "%.1f") << " | "
           << (b < g.residual.size() ? fmt(g.residual[b], "%.2g") : "n/a") << " |\n";
    }
  }
}

// report.md's "Figures" section. Captions say what the renders cannot (their cells carry no
// text): columns and units.
void figures_md(std::ostringstream& md, const Report& rep, const std::vector<std::string>& figures) {
  md << "\n## Figures\n\n";
  std::string methods;
  for (const auto& m : rep.table1.methods) methods += (methods.empty() ? "" : " | ") + m;
  for (const auto& f : figures) {
    md << "![" << f << "](" << f << ")\n\n";
    if (f == "figures/registrations.png")
      md << "*Rows: held-out scans. Columns: ground truth | scan | " << methods << ".*\n\n";
    else if (f == "figures/error_maps.png")
      md << "*Rows: held-out scans. Columns: " << methods
         << ". Colour: distance of each registered vertex to the scan surface, in mm (colour bar).*\n\n";
  }
}

// The whole of report.md, from report.json (j) and the report it was written from.
std::string report_md(const nlohmann::json& j, const Report& rep, const EvalData& data,
                      const std::vector<std::string>& failed, const std::vector<std::string>& figures) {
  std::ostringstream md;
  md << status_line(j) << "\n\n# baresa evaluation report (" << rep.protocol.name << ")\n\n"
     << "Regenerate with:\n\n```\n" << rep.command << "\n```\n\n"
     << "Every number below except the seconds is deterministic for this command, build and OpenCL "
        "device (fixed seeds, fixed summation orders). Computation summed over the cells (Table 3): "
     << fmt(cells_seconds(j), "%.1f") << " s; this invocation " << fmt(rep.seconds, "%.1f")
     << " s (a resumed run reuses the cells stored in the report folder).\n";
  if (!failed.empty()) {
    md << "\n## Failed cells\n\n";
    for (const auto& f : failed) md << "* " << f << "\n";
  }
  md << "\n## Stages\n\n";
  for (const auto& s : rep.stages) md << "* " << s << "\n";
  protocol_md(md, rep, data);
  table1_section_md(md, j, rep, data);
  table2_section_md(md, j, rep, data);
  table3_table4_md(md, j, rep);
  transfer_generation_md(md, rep, data);
  figures_md(md, rep, figures);
  return md.str();
}

}  // namespace

std::vector<std::string> write_report(const std::string& dir, const Report& rep,
                                      const EvalData& data) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "figures", ec);
  if (ec) throw InputError(dir + ": cannot create the report directory: " + ec.message());
  const std::vector<std::string> figures = write_figures(dir, rep, data);
  const std::vector<std::string> failed = failed_cells(rep, data);
  const nlohmann::json j = report_json(rep, data, failed, figures);
  write_text(dir + "/report.json", j.dump(1) + "\n");
  write_text(dir + "/report.md", report_md(j, rep, data, failed, figures));
  return figures;
}

std::string readme_results_block(const std::string& report_json, const std::string& prefix) {
  const nlohmann::json j = nlohmann::json::parse(report_json, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "baresa-eval-report" ||
      j.value("version", 0) < 2)
    throw InputError("report.json: not a baresa eval report (format baresa-eval-report, version 2)");
  // The command with its output folder written as DIR (where the run wrote is no part of it).
  std::string command = j["command"].get<std::string>();
  if (const auto at = command.rfind(" --out "); at != std::string::npos) command = command.substr(0, at) + " --out DIR";
  std::ostringstream md;
  md << "<!-- results: written by `baresa eval --readme` from report.json; do not edit by hand -->\n\n"
     << "From `" << command << "` at baresa " << j["machine"]["baresa_version"].get<std::string>() << " (" << j["protocol"]["name"].get<std::string>()
     << " protocol, " << j["machine"]["cpu"].get<std::string>() << ", " << j["machine"]["cores"].get<int>()
     << " threads, " << fmt(cells_seconds(j), "%.0f") << " s of computation summed over its cells). " << status_line(j) << "\n\n"
     << "**Table 1: registration of raw scans** (vertex error to the truth; Chamfer, sqrt varifold, "
        "Hausdorff to the scan)\n"
     << table1_md(j) << "\n**Table 2: interpolation and extrapolation** against the ground truth "
        "(paper: every window frame; strict: the frames not given)\n"
     << table2_md(j) << "\n**Table 4: BaRe-ESA against the linear model** (strict means)\n" << table4_md(j)
     << "\n";
  for (const std::string f : {"figures/registrations.png", "figures/interpolation_chamfer.svg"})
    for (const auto& g : j["figures"])
      if (g == f) md << "![" << f << "](" << prefix << f << ")\n\n";
  md << "<!-- end of results -->\n";
  return md.str();
}

}  // namespace baresa::eval

namespace baresa::eval {

std::string readme_results_block_of_folder(const std::string& report_dir, const std::optional<std::string>& prefix) {
  const std::string path = report_dir + "/report.json";
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  return readme_results_block(text.str(), prefix ? *prefix : report_dir + "/");
}

}  // namespace baresa::eval
