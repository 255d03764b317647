// report.md, report.json and the figures of `baresa eval`.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/eval/line_chart.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/render/image.hpp>
#include <baresa/render/render.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
std::string fmt_opt(const std::optional<double>& v) { return v ? fmt(*v) : "n/a"; }

nlohmann::json to_json(const MetricValues& m) {
  return {{"mse", m.mse ? nlohmann::json(*m.mse) : nlohmann::json(nullptr)},
          {"hausdorff", m.hausdorff},
          {"chamfer", m.chamfer},
          {"chamfer_squared", m.chamfer_squared},
          {"varifold", m.varifold},
          {"sqrt_varifold", m.sqrt_varifold}};
}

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
          {"match_schedule", p.match_schedule},
          {"match_iterations", p.match_iterations},
          {"geodesic_iterations", p.geodesic_iterations},
          {"latent_schedule", p.latent_schedule},
          {"training", {{"identities", p.train_identities},
                        {"seed", p.train_seed},
                        {"shape_seed", p.train_shape_seed},
                        {"motions", "train split"},
                        {"frames_per_motion", p.train_frames},
                        {"pose_dims", p.pose_dims},
                        {"shape_dims", p.shape_dims},
                        {"max_samples", p.train_max_samples}}},
          {"metrics", {{"samples", c.surface.samples},
                       {"sample_seed", c.surface.seed},
                       {"sigma", c.sigma},
                       {"varifold", c.dense ? "dense" : "truncated at 4.01 sigma"}}}};
}

void write_text(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
}

// The methods of a table that have results for `task`.
std::vector<std::string> methods_with(const SequenceTable& t, const std::string& task) {
  std::vector<std::string> out;
  for (const auto& m : t.methods)
    for (const auto& r : t.results)
      if (r.method == m && r.task == task) {
        out.push_back(m);
        break;
      }
  return out;
}

}  // namespace

std::vector<std::string> write_report(const std::string& dir, const Report& rep,
                                      const EvalData& data) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "figures", ec);
  if (ec) throw InputError(dir + ": cannot create the report directory: " + ec.message());
  std::vector<std::string> figures;

  // ---- figures: registrations beside scans, error maps ----
  const size_t shown = std::min<size_t>(data.scans.size(), 3);
  if (!rep.table1.results.empty() && shown > 0) {
    std::vector<Mesh> meshes;
    for (size_t s = 0; s < shown; ++s) {
      meshes.push_back(data.scans[s].truth);
      meshes.push_back(data.scans[s].scan);
      for (const auto& r : rep.table1.results)
        if (r.scan == static_cast<int>(s)) meshes.push_back(r.registration);
    }
    RenderOptions ro;
    ro.columns = 2 + static_cast<int>(rep.table1.methods.size());
    ro.width = 220 * ro.columns;
    ro.height = 300 * static_cast<int>(shown) + 60;
    ro.title = "registrations beside their scans and the ground truth";
    if (meshes.size() == shown * ro.columns) {  // every method registered every scan shown: one row each
      ro.column_labels = {"truth", "scan"};
      for (const auto& m : rep.table1.methods) ro.column_labels.push_back(m);
      for (size_t s = 0; s < shown; ++s) ro.row_labels.push_back("scan " + std::to_string(s));
    }
    write_png(dir + "/figures/registrations.png", render(meshes, ro));
    figures.push_back("figures/registrations.png");

    std::vector<Mesh> regs;
    std::vector<Eigen::VectorXd> errors;
    for (size_t s = 0; s < shown; ++s)
      for (const auto& r : rep.table1.results)
        if (r.scan == static_cast<int>(s)) {
          regs.push_back(r.registration);
          errors.push_back(1e3 * vertex_distances_to_surface(r.registration, data.scans[s].scan));  // mm
        }
    double hi = 0.0;
    for (const auto& e : errors) hi = std::max(hi, e.maxCoeff());
    hi = std::max(hi, 1e-3);
    std::vector<VertexColors> colors;
    for (const auto& e : errors) colors.push_back(colormap(e, 0.0, hi));
    RenderOptions eo;
    eo.columns = static_cast<int>(rep.table1.methods.size());
    eo.width = 240 * eo.columns + 120;
    eo.height = 300 * static_cast<int>(shown) + 60;
    eo.colorbar = true;
    eo.colorbar_range = {0.0, hi};
    eo.colorbar_label = "distance to the scan, mm";  // of each registered vertex
    eo.title = "registrations coloured by each vertex's distance to its scan";
    if (regs.size() == shown * eo.columns) {
      eo.column_labels = rep.table1.methods;
      for (size_t s = 0; s < shown; ++s) eo.row_labels.push_back("scan " + std::to_string(s));
    }
    write_png(dir + "/figures/error_maps.png", render(regs, eo, colors));
    figures.push_back("figures/error_maps.png");
  }

  // ---- figures: error against time along the paths ----
  for (const std::string task : {"interpolation", "extrapolation"})
    for (const auto& metric : {std::string("chamfer"), std::string("sqrt_varifold")}) {
      LineChart chart;
      chart.title = task + ": " + (metric == "chamfer" ? "Chamfer (m)" : "sqrt varifold") +
                    " against the ground truth, mean over sequences";
      chart.x_label = "window position k (frame = start + k * stride)";
      chart.y_label = metric == "chamfer" ? "Chamfer distance (m)" : "sqrt(D) at 0.025 m";
      for (const auto& m : methods_with(rep.table2, task)) {
        std::map<int, std::pair<double, int>> acc;
        for (const auto& r : rep.table2.results)
          if (r.task == task && r.method == m)
            for (size_t i = 0; i < r.compared.size(); ++i) {
              auto& a = acc[r.compared[i]];
              a.first += metric == "chamfer" ? r.per_frame[i].chamfer : r.per_frame[i].sqrt_varifold;
              ++a.second;
            }
        ChartSeries s;
        s.name = m;
        for (const auto& [k, a] : acc) {
          s.x.push_back(k);
          s.y.push_back(a.first / a.second);
        }
        chart.series.push_back(s);
      }
      if (chart.series.empty()) continue;
      chart.width = 760;
      const std::string name = "figures/" + task + "_" + metric + ".svg";
      write_text(dir + "/" + name, line_chart_svg(chart));
      figures.push_back(name);
    }

  // ---- report.json ----
  nlohmann::json j;
  j["format"] = "baresa-eval-report";
  j["version"] = 1;
  j["command"] = rep.command;
  j["model"] = rep.model;
  j["protocol"] = protocol_json(rep.protocol, rep.metrics);
  j["machine"] = {{"cpu", rep.machine.cpu},   {"cores", rep.machine.cores},
                  {"os", rep.machine.os},     {"device", rep.machine.device},
                  {"compiler", rep.machine.compiler}, {"baresa_version", rep.machine.version}};
  j["seconds"] = rep.seconds;
  j["missing"] = rep.missing;
  j["figures"] = figures;
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& s : data.scans)
    scans.push_back({{"label", s.label}, {"kind", s.kind}, {"seed", s.seed},
                     {"vertices", s.scan.V.rows()}, {"faces", s.scan.F.rows()}});
  j["scans"] = scans;
  nlohmann::json t1 = nlohmann::json::array();
  for (const auto& r : rep.table1.results) {
    nlohmann::json row = to_json(r.metrics);
    row["scan"] = data.scans[r.scan].label;
    row["method"] = r.method;
    row["seconds"] = r.seconds;
    t1.push_back(row);
  }
  nlohmann::json t1mean = nlohmann::json::object();
  for (const auto& m : rep.table1.methods) {
    std::vector<MetricValues> v;
    for (const auto& r : rep.table1.results) if (r.method == m) v.push_back(r.metrics);
    t1mean[m] = to_json(mean_metrics(v));
  }
  j["table1"] = {{"methods", rep.table1.methods}, {"rows", t1}, {"mean", t1mean}};
  nlohmann::json t2 = nlohmann::json::array();
  for (const auto& r : rep.table2.results) {
    nlohmann::json frames = nlohmann::json::array();
    for (size_t i = 0; i < r.compared.size(); ++i) {
      nlohmann::json f = to_json(r.per_frame[i]);
      f["k"] = r.compared[i];
      f["frame"] = data.sequences[r.sequence].frames[r.compared[i]];
      frames.push_back(f);
    }
    t2.push_back({{"motion", data.sequences[r.sequence].motion},
                  {"identity", data.sequences[r.sequence].identity},
                  {"task", r.task}, {"method", r.method}, {"seconds", r.seconds},
                  {"mean", to_json(r.mean)}, {"frames", frames}});
  }
  j["table2"] = {{"methods", rep.table2.methods}, {"rows", t2}};
  nlohmann::json t3 = nlohmann::json::array();
  for (const auto& r : rep.table3)
    t3.push_back({{"task", r.task}, {"method", r.method}, {"count", r.count},
                  {"mean_seconds", r.mean_seconds}, {"total_seconds", r.total_seconds}});
  j["table3"] = t3;
  nlohmann::json t4 = nlohmann::json::array();
  for (const auto& r : rep.table4)
    t4.push_back({{"task", r.task}, {"method", r.method}, {"mean", to_json(r.mean)},
                  {"sequences", r.sequences}});
  j["table4"] = {{"methods", rep.table4_methods}, {"rows", t4}};
  write_text(dir + "/report.json", j.dump(1) + "\n");

  // ---- report.md ----
  std::ostringstream md;
  const EvalProtocol& p = rep.protocol;
  md << "# baresa evaluation report (" << p.name << ")\n\n"
     << "Regenerate with:\n\n```\n" << rep.command << "\n```\n\n"
     << "Every number below is deterministic for this command, build and OpenCL device "
        "(fixed seeds, fixed summation orders). Total time " << fmt(rep.seconds, "%.1f")
     << " s.\n\n## Protocol\n\n"
     << "* body: `" << p.body << "`" << (p.body == "mannequin" ? " (built-in, " +
        std::to_string(p.mannequin_resolution) + " vertices)" : " (template_low connectivity)")
     << "; template " << data.template_mesh.V.rows() << " vertices\n"
     << "* held-out identities: " << p.identities << ", shape c ~ N(0,1) clamped to +-"
     << p.shape_limit << ", seed " << p.identity_seed << "\n"
     << "* test motions:";
  for (const auto& m : p.motions) md << " `" << m << "`";
  md << "; windows of N = " << p.window << " frames, " << p.stride
     << " frames apart at 60 fps, centred in each motion\n"
     << "* scans (Table 1): the middle frame of every window, re-meshed at " << p.scan.voxel
     << " m, normal noise " << p.scan.noise << " m, " << p.scan.holes << " holes of radius ~"
     << p.scan.hole_radius << " m, every third scan partial (4 cameras); seed " << p.scan_seed
     << " + index\n"
     << "* metrics: " << rep.metrics.surface.samples
     << " area-uniform surface samples per mesh (seed " << rep.metrics.surface.seed
     << "), exact point-to-triangle distances; varifold sigma " << rep.metrics.sigma
     << " m, k = (n.n')^2; MSE = mean squared vertex distance (m^2) to the ground truth\n"
     << "* vertex-space match: schedule `" << p.match_schedule << "`"
     << (p.match_iterations > 0 ? ", " + std::to_string(p.match_iterations) + " iterations per stage" : "")
     << "; H2 geodesic: " << p.geodesic_iterations << " L-BFGS iterations per level\n"
     << "* interpolation gets the first and last ground-truth frames of a window, extrapolation "
        "the first two; all other frames are compared with the ground truth\n";
  md << "* latent model: " << rep.model << "; training (without --model): "
     << p.train_identities << " identities (seeds " << p.train_seed << ", " << p.train_shape_seed
     << ") performing the train split" << (p.train_frames > 0 ? " (first " +
        std::to_string(p.train_frames) + " frames of each motion)" : "")
     << ", at most " << p.pose_dims << " pose and " << p.shape_dims << " shape dimensions, "
     << p.train_max_samples << " pose samples; latent retrieval schedule `" << p.latent_schedule
     << "`\n";
  if (!rep.missing.empty()) {
    md << "\n## Missing\n\n";
    for (const auto& m : rep.missing) md << "* " << m << "\n";
  }

  md << "\n## Table 1: registration of held-out scans\n\n"
     << "MSE (m^2) against the ground-truth registration; Hausdorff and Chamfer (m) and "
        "sqrt(varifold) against the scan.\n\n"
     << "| scan | kind | method | MSE | Hausdorff | Chamfer | sqrt varifold | seconds |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rep.table1.results)
    md << "| " << data.scans[r.scan].label << " | " << data.scans[r.scan].kind << " | "
       << r.method << " | " << fmt_opt(r.metrics.mse) << " | " << fmt(r.metrics.hausdorff)
       << " | " << fmt(r.metrics.chamfer) << " | " << fmt(r.metrics.sqrt_varifold) << " | "
       << fmt(r.seconds, "%.2f") << " |\n";
  for (const auto& m : rep.table1.methods) {
    std::vector<MetricValues> v;
    for (const auto& r : rep.table1.results) if (r.method == m) v.push_back(r.metrics);
    const MetricValues mean = mean_metrics(v);
    md << "| **mean** | | " << m << " | " << fmt_opt(mean.mse) << " | " << fmt(mean.hausdorff)
       << " | " << fmt(mean.chamfer) << " | " << fmt(mean.sqrt_varifold) << " | |\n";
  }

  md << "\n## Table 2: interpolation and extrapolation\n\n"
     << "Mean over the frames not given to the method and over identities; Hausdorff and "
        "Chamfer in metres, sqrt(varifold).\n";
  std::vector<std::string> motions = p.motions;
  motions.push_back("");
  for (const std::string task : {"interpolation", "extrapolation"}) {
    const auto ms = methods_with(rep.table2, task);
    if (ms.empty()) continue;
    md << "\n### " << task << "\n\n| motion |";
    for (const auto& m : ms) md << " H " << m << " | C " << m << " | V " << m << " |";
    md << "\n|---|";
    for (size_t i = 0; i < 3 * ms.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& motion : motions) {
      md << "| " << (motion.empty() ? "**mean**" : motion) << " |";
      for (const auto& m : ms) {
        const auto v = sequence_mean(data, rep.table2, task, m, motion);
        if (v)
          md << " " << fmt(v->hausdorff) << " | " << fmt(v->chamfer) << " | "
             << fmt(v->sqrt_varifold) << " |";
        else
          md << " n/a | n/a | n/a |";
      }
      md << "\n";
    }
  }

  md << "\n## Table 3: time per task\n\n"
     << "Machine: " << rep.machine.cpu << ", " << rep.machine.cores << " hardware threads, "
     << rep.machine.os << "; OpenCL device: " << rep.machine.device << "; baresa "
     << rep.machine.version << ", " << rep.machine.compiler
     << ". Wall-clock seconds (upper bounds on a shared machine).\n\n"
     << "| task | method | count | mean s | total s |\n|---|---|---|---|---|\n";
  for (const auto& r : rep.table3)
    md << "| " << r.task << " | " << r.method << " | " << r.count << " | "
       << fmt(r.mean_seconds, "%.2f") << " | " << fmt(r.total_seconds, "%.2f") << " |\n";

  md << "\n## Table 4: BaRe-ESA against the linear model\n\n"
     << "Means of Table 2 (Hausdorff, Chamfer in metres; sqrt varifold).\n\n"
     << "| task | method | Hausdorff | Chamfer | sqrt varifold | MSE | sequences |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : rep.table4)
    md << "| " << r.task << " | " << r.method << " | " << fmt(r.mean.hausdorff) << " | "
       << fmt(r.mean.chamfer) << " | " << fmt(r.mean.sqrt_varifold) << " | "
       << fmt_opt(r.mean.mse) << " | " << r.sequences << " |\n";
  for (const auto& m : rep.table4_methods) {
    bool present = false;
    for (const auto& r : rep.table4) present = present || r.method == m;
    if (!present) md << "| (all) | " << m << " | n/a | n/a | n/a | n/a | 0 |\n";
  }

  md << "\n## Figures\n\n";
  // Captions say what the renders cannot (their cells carry no text): columns and units.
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
  write_text(dir + "/report.md", md.str());
  return figures;
}

}  // namespace baresa::eval
