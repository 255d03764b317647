// Tables 1-4 of the evaluation report and the vertex-space methods.
#include <baresa/cl/compute_choice.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/transfer.hpp>

#include "eval/cell_store.hpp"
#include "eval/report_json.hpp"
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/schedule.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <algorithm>
#include <limits>
#include <map>
#include <sys/utsname.h>
#include <thread>

#ifndef BARESA_VERSION
#define BARESA_VERSION "unknown"
#endif

namespace baresa::eval {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
std::string one_decimal(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string sequence_label(const EvalSequence& s) {
  return s.motion + " id" + std::to_string(s.identity);
}
}  // namespace

nlohmann::json self_check_json(const std::optional<RegistrationSelfCheck>& check) {
  if (!check) return nullptr;
  return {{"unexplained", check->unexplained},
          {"warnings", check->warnings},
          {"retried", check->retried},
          {"retry_taken", check->retry_taken}};
}

std::optional<RegistrationSelfCheck> self_check_from_json(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  RegistrationSelfCheck c;
  c.unexplained = j.at("unexplained").get<double>();
  c.warnings = j.at("warnings").get<std::vector<std::string>>();
  c.retried = j.at("retried").get<bool>();
  c.retry_taken = j.at("retry_taken").get<bool>();
  return c;
}

std::string self_check_words(const std::optional<RegistrationSelfCheck>& check) {
  if (!check) return "";
  std::string w = check->warnings.empty() ? "no warning" : "warned";
  if (check->unexplained > 0 || !check->warnings.empty()) {
    char buf[80];
    std::snprintf(buf, sizeof buf, ": %.1f %% of the scan unexplained", 100.0 * check->unexplained);
    w += buf;
  }
  if (check->retried) w += check->retry_taken ? ", searched again, the second kept" : ", searched again, the first kept";
  return w;
}

MetricValues measure(const Mesh& result, const Mesh& reference, const CompareOptions& options) {
  const Comparison c = compare_meshes(result, reference, options);
  MetricValues m;
  if (c.vertex) {
    m.mse = c.vertex->mse;
    m.vertex_error = c.vertex->mean;
  }
  m.hausdorff = c.surface.hausdorff;
  m.chamfer = c.surface.chamfer;
  m.chamfer_squared = c.surface.chamfer_squared;
  m.varifold = c.varifold;
  m.sqrt_varifold = c.sqrt_varifold;
  return m;
}

MetricValues mean_metrics(const std::vector<MetricValues>& values) {
  MetricValues m;
  if (values.empty()) return m;
  bool all_mse = true, all_vertex = true;
  double mse = 0.0, vertex = 0.0;
  for (const auto& v : values) {
    m.hausdorff += v.hausdorff;
    m.chamfer += v.chamfer;
    m.chamfer_squared += v.chamfer_squared;
    m.varifold += v.varifold;
    m.sqrt_varifold += v.sqrt_varifold;
    if (v.mse) mse += *v.mse; else all_mse = false;
    if (v.vertex_error) vertex += *v.vertex_error; else all_vertex = false;
  }
  const double n = static_cast<double>(values.size());
  m.hausdorff /= n;
  m.chamfer /= n;
  m.chamfer_squared /= n;
  m.varifold /= n;
  m.sqrt_varifold /= n;
  if (all_mse) m.mse = mse / n;
  if (all_vertex) m.vertex_error = vertex / n;
  return m;
}

// ---- methods -------------------------------------------------------------------------------

RegistrationMethod vertex_match_method(const Mesh& template_mesh, const EvalProtocol& protocol,
                                       const std::string& device) {
  MatchOptions o;
  o.schedule = builtin_schedule(protocol.match_schedule);
  if (protocol.match_iterations > 0)
    for (auto& st : o.schedule.stages) st.iterations = protocol.match_iterations;
  o.progress = false;
  o.varifold_compute.device = device;
  o.h2_compute.device = device;
  return {{"match (vertex space)"}, [template_mesh, o](const EvalScan& scan) {
            const auto t0 = std::chrono::steady_clock::now();
            const MatchResult r = match(template_mesh, scan.scan, o);
            return std::vector<RegistrationOutput>{{r.mesh(r.path.size() - 1), seconds_since(t0), std::nullopt}};
          }};
}

SequenceMethod linear_method(const std::string& name) {
  SequenceMethod m;
  m.name = name;
  m.interpolate = [](const Mesh& a, const Mesh& b, int n) {
    std::vector<Mesh> path;
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / (n - 1);
      path.push_back(Mesh{(1 - t) * a.V + t * b.V, a.F});
    }
    return path;
  };
  m.extrapolate = [](const Mesh& a, const Mesh& b, int n) {
    std::vector<Mesh> path;
    for (int k = 0; k < n; ++k) path.push_back(Mesh{a.V + static_cast<double>(k) * (b.V - a.V), a.F});
    return path;
  };
  return m;
}

SequenceMethod h2_geodesic_method(const Mesh& template_mesh, const EvalProtocol& protocol,
                                  const std::string& device) {
  const ComputeOptions c =
      choose_compute({Backend::OpenCL, Precision::Float64, device}, Fp64Fallback::Float32).compute;
  auto metric = std::make_shared<const H2Metric>(template_mesh.F, template_mesh.V.rows(),
                                                 H2Parameters{}, c);
  GeodesicOptions go;
  go.lbfgs.max_iterations = protocol.geodesic_iterations;
  go.progress = false;
  SequenceMethod m;
  m.name = "H2 geodesic (vertex space)";
  m.interpolate = [metric, go](const Mesh& a, const Mesh& b, int n) {
    GeodesicOptions o = go;
    o.points = n > 3 ? std::vector<int>{3, n} : std::vector<int>{n};
    const GeodesicResult r = geodesic(metric, a.V, b.V, o);
    std::vector<Mesh> path;
    for (const auto& q : r.path) path.push_back(Mesh{q, a.F});
    return path;
  };
  return m;
}

// ---- Table 1 -------------------------------------------------------------------------------

RegistrationTable registration_table(const EvalData& data,
                                     const std::vector<RegistrationMethod>& methods,
                                     const CompareOptions& options, CellStore* store,
                                     int keep_meshes) {
  RegistrationTable t;
  for (const auto& m : methods) t.methods.insert(t.methods.end(), m.names.begin(), m.names.end());
  const auto t_stage = std::chrono::steady_clock::now();
  for (size_t s = 0; s < data.scans.size(); ++s) {
    const EvalScan& scan = data.scans[s];
    const bool keep = static_cast<int>(s) < keep_meshes;
    for (const auto& m : methods) {
      // One cell per (scan, method): every row the method gives, or its failure.
      std::string key = "table1/" + std::to_string(s) + "/";
      for (const auto& n : m.names) key += n + ";";
      auto compute = [&]() {
        nlohmann::json cell = {{"rows", nlohmann::json::array()}};
        std::vector<RegistrationOutput> out;
        try {
          out = m.run(scan);
          if (out.size() != m.names.size())
            throw Error("returned " + std::to_string(out.size()) + " registrations for " +
                        std::to_string(m.names.size()));
        } catch (const DeviceError&) {
          throw;  // the device, not the method: the run stops (exit 1)
        } catch (const Error& e) {  // a method that fails on one scan is reported, not fatal
          cell["failure"] = e.what();
          return cell;
        }
        for (size_t i = 0; i < out.size(); ++i) {
          MetricValues metrics = measure(out[i].mesh, scan.scan, options);
          // Vertex error and MSE against the ground truth (template connectivity).
          const auto v = vertex_errors(out[i].mesh, scan.truth);
          metrics.mse = v ? std::optional<double>(v->mse) : std::nullopt;
          metrics.vertex_error = v ? std::optional<double>(v->mean) : std::nullopt;
          nlohmann::json row = {{"metrics", metrics_json(metrics)}, {"seconds", out[i].seconds}};
          if (out[i].check) row["check"] = self_check_json(out[i].check);
          if (keep) row["vertices"] = vertices_json(out[i].mesh.V);
          cell["rows"].push_back(row);
        }
        return cell;
      };
      bool stored = false;
      const nlohmann::json cell = store ? store->get(key, compute, &stored) : compute();
      for (size_t i = 0; i < m.names.size(); ++i) {
        RegistrationResult r;
        r.scan = static_cast<int>(s);
        r.method = m.names[i];
        if (cell.contains("failure")) {
          r.failure = cell["failure"].get<std::string>();
        } else {
          const auto& row = cell["rows"][i];
          r.metrics = metrics_from_json(row["metrics"]);
          r.seconds = row["seconds"].get<double>();
          if (row.contains("check")) r.check = self_check_from_json(row["check"]);
          if (row.contains("vertices"))
            r.registration = Mesh{vertices_from_json(row["vertices"]), data.template_mesh.F};
        }
        progress("eval: Table 1, " + r.method + " on " + scan.label + ": " +
                 (r.failure.empty() ? (r.metrics.vertex_error
                                           ? one_decimal(1e3 * *r.metrics.vertex_error) + " mm"
                                           : std::string("done"))
                                    : "FAILED: " + r.failure) +
                 (stored ? " (stored cell)" : "") + " [" + one_decimal(seconds_since(t_stage)) + " s]");
        t.results.push_back(std::move(r));
      }
    }
  }
  return t;
}

std::vector<RegistrationMean> registration_means(const EvalData& data, const RegistrationTable& t,
                                                 const std::string& set) {
  std::vector<RegistrationMean> out;
  std::map<int, bool> all_ok;  // scan -> every method succeeded
  for (const auto& r : t.results) {
    if (!set.empty() && data.scans[r.scan].set != set) continue;
    auto it = all_ok.emplace(r.scan, true).first;
    if (!r.failure.empty()) it->second = false;
  }
  for (const auto& m : t.methods) {
    RegistrationMean mean;
    mean.method = m;
    std::vector<MetricValues> v;
    for (const auto& r : t.results) {
      if (r.method != m || !all_ok.count(r.scan)) continue;
      if (!r.failure.empty()) ++mean.failed;
      if (r.check && !r.check->warnings.empty()) ++mean.warned;
      if (!all_ok[r.scan]) continue;
      v.push_back(r.metrics);
      mean.seconds += r.seconds;
    }
    mean.scans = static_cast<int>(v.size());
    mean.mean = mean_metrics(v);
    if (!v.empty()) mean.seconds /= static_cast<double>(v.size());
    out.push_back(mean);
  }
  return out;
}

// ---- Table 2 -------------------------------------------------------------------------------

namespace {
nlohmann::json transform_json(const SimilarityTransform& g) {
  return {{"rotation", std::vector<double>(g.rotation.data(), g.rotation.data() + 9)},
          {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
          {"scale", g.scale}};
}
SimilarityTransform transform_from_json(const nlohmann::json& j) {
  SimilarityTransform g;
  const auto r = j["rotation"].get<std::vector<double>>();
  for (int i = 0; i < 9; ++i) g.rotation.data()[i] = r[i];
  const auto t = j["translation"].get<std::vector<double>>();
  g.translation = Eigen::Vector3d(t[0], t[1], t[2]);
  g.scale = j["scale"].get<double>();
  return g;
}
}  // namespace

WindowRegistrations register_window_scans(const EvalData& data, const ScanRegistrar& registrar,
                                          CellStore* store) {
  WindowRegistrations w;
  const auto t_stage = std::chrono::steady_clock::now();
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const EvalSequence& seq = data.sequences[s];
    w.done.emplace_back(seq.scans.size());
    w.failure.emplace_back(seq.scans.size());
    for (size_t slot = 0; slot < seq.scans.size(); ++slot) {
      const WindowScan& ws = seq.scans[slot];
      const std::string key = "window/" + std::to_string(s) + "/" + std::to_string(ws.position);
      const nlohmann::json cell = method_cell(store, key, [&]() -> nlohmann::json {
        const ScanRegistration r = registrar(ws.scan);
        return {{"code", std::vector<double>(r.code.data(), r.code.data() + r.code.size())},
                {"scan_to_model", transform_json(r.scan_to_model)},
                {"seconds", r.seconds},
                {"check", self_check_json(r.check)}};
      });
      const std::string label = sequence_label(seq) + " frame " + std::to_string(seq.frames[ws.position]);
      if (cell.contains("failure")) {
        w.failure[s][slot] = cell["failure"].get<std::string>();
        progress("eval: window scan " + label + ": FAILED: " + w.failure[s][slot]);
        continue;
      }
      ScanRegistration r;
      const auto c = cell["code"].get<std::vector<double>>();
      r.code = Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
      r.scan_to_model = transform_from_json(cell["scan_to_model"]);
      r.scan_in_model_frame = Mesh{r.scan_to_model.apply(ws.scan.V), ws.scan.F};
      r.seconds = cell["seconds"].get<double>();
      if (cell.contains("check")) r.check = self_check_from_json(cell["check"]);
      const std::string words = self_check_words(r.check);
      w.done[s][slot] = std::move(r);
      progress("eval: registered window scan " + label + (words.empty() ? "" : " (" + words + ")") + " [" +
               one_decimal(seconds_since(t_stage)) + " s]");
    }
  }
  return w;
}

std::pair<int, int> strict_positions(const std::string& task, int n) {
  return task == "interpolation" ? std::pair<int, int>{1, n - 2} : std::pair<int, int>{2, n - 1};
}

namespace {

// The registration of sequence s's window scan at `position` (a slot of seq.scans); null, with
// *failure set when that registration failed, where there is none.
const ScanRegistration* window_scan_registration(const WindowRegistrations* scans, const EvalSequence& seq,
                                                 size_t s, int position, std::string* failure) {
  if (!scans) return nullptr;
  for (size_t slot = 0; slot < seq.scans.size(); ++slot)
    if (seq.scans[slot].position == position) {
      if (scans->done[s][slot]) return &*scans->done[s][slot];
      *failure = "the registration of the scan of window position " + std::to_string(position) +
                 " failed: " + scans->failure[s][slot];
      return nullptr;
    }
  return nullptr;
}

// One Table 2 cell: method m's path for sequence s (from its ground-truth ends or from the
// registrations of its window scans), measured frame by frame against the truth; {"failure"}
// where the method failed.
nlohmann::json sequence_cell(const SequenceMethod& m, const EvalSequence& seq, size_t s, bool interp,
                             bool from_scans, const WindowRegistrations* scans, const CompareOptions& options) {
  const int n = static_cast<int>(seq.truth.size());
  nlohmann::json cell;
  std::vector<Mesh> path;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (!from_scans) {
      path = interp ? m.interpolate(seq.truth.front(), seq.truth.back(), n)
                    : m.extrapolate(seq.truth[0], seq.truth[1], n);
    } else {
      std::string failure;
      const ScanRegistration* a = window_scan_registration(scans, seq, s, 0, &failure);
      const ScanRegistration* b =
          a ? window_scan_registration(scans, seq, s, interp ? n - 1 : 1, &failure) : nullptr;
      if (!a || !b) throw Error(failure.empty() ? "no scan of an end" : failure);
      try {
        path = interp ? m.interpolate_scans(*a, *b, n) : m.extrapolate_scans(*a, *b, n);
      } catch (const DeviceError&) {
        throw;
      } catch (const Error& e) {
        // What the two registrations said of themselves: a path from a wrong end fails for that.
        std::string ends;
        for (const auto& [what, r] : {std::pair<const char*, const ScanRegistration*>{"first", a}, {"second", b}})
          if (r->check && !r->check->warnings.empty())
            ends += std::string(ends.empty() ? "" : "; ") + "the " + what + " end's registration " + self_check_words(r->check);
        throw Error(std::string(e.what()) + (ends.empty() ? "" : " (" + ends + ")"));
      }
    }
    if (static_cast<int>(path.size()) != n)
      throw Error("returned " + std::to_string(path.size()) + " frames for " + std::to_string(n));
  } catch (const DeviceError&) {
    throw;
  } catch (const Error& e) {  // e.g. a shooting step that does not converge
    return nlohmann::json{{"failure", e.what()}};
  }
  cell["seconds"] = seconds_since(t0);
  cell["frames"] = nlohmann::json::array();
  for (int k = 0; k < n; ++k) cell["frames"].push_back(metrics_json(measure(path[k], seq.truth[k], options)));
  return cell;
}

// A Table 2 row from its cell: the failure, or the per-frame metrics with their strict and
// paper means over a window of n frames.
SequenceResult sequence_result(const nlohmann::json& cell, size_t s, const std::string& task,
                               const std::string& input, const std::string& method, int n) {
  SequenceResult r;
  r.sequence = static_cast<int>(s);
  r.task = task;
  r.input = input;
  r.method = method;
  if (cell.contains("failure")) {
    r.failure = cell["failure"].get<std::string>();
  } else {
    r.seconds = cell["seconds"].get<double>();
    for (const auto& f : cell["frames"]) r.per_frame.push_back(metrics_from_json(f));
    const auto [first, last] = strict_positions(task, n);
    r.mean = mean_metrics({r.per_frame.begin() + first, r.per_frame.begin() + last + 1});
    r.paper = mean_metrics(r.per_frame);
  }
  return r;
}

}  // namespace

SequenceTable sequence_table(const EvalData& data, const std::vector<SequenceMethod>& methods,
                             const CompareOptions& options, CellStore* store,
                             const WindowRegistrations* scans) {
  SequenceTable t;
  for (const auto& m : methods) t.methods.push_back(m.name);
  const auto t_stage = std::chrono::steady_clock::now();
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const EvalSequence& seq = data.sequences[s];
    const int n = static_cast<int>(seq.truth.size());
    for (const std::string input : {"ground truth", "scans"})
      for (const auto& m : methods)
        for (const std::string task : {"interpolation", "extrapolation"}) {
          const bool interp = task == "interpolation";
          const bool from_scans = input == "scans";
          if (from_scans && (!scans || seq.scans.empty())) continue;
          if (!from_scans && !(interp ? m.interpolate : m.extrapolate)) continue;
          if (from_scans && !(interp ? m.interpolate_scans : m.extrapolate_scans)) continue;
          const std::string key = "table2/" + std::to_string(s) + "/" + input + "/" + task + "/" + m.name;
          auto compute = [&]() { return sequence_cell(m, seq, s, interp, from_scans, scans, options); };
          bool stored = false;
          const nlohmann::json cell = store ? store->get(key, compute, &stored) : compute();
          SequenceResult r = sequence_result(cell, s, task, input, m.name, n);
          progress("eval: Table 2, " + m.name + " " + task + " of " + sequence_label(seq) + " from " +
                   input + ": " +
                   (r.failure.empty() ? "Chamfer " + one_decimal(1e3 * r.mean.chamfer) + " mm"
                                      : "FAILED: " + r.failure) +
                   (stored ? " (stored cell)" : "") + " [" + one_decimal(seconds_since(t_stage)) + " s]");
          t.results.push_back(std::move(r));
        }
  }
  return t;
}

std::optional<MetricValues> sequence_mean(const EvalData& data, const SequenceTable& table,
                                          const std::string& task, const std::string& method,
                                          const std::string& motion, const std::string& input,
                                          const std::vector<std::string>& over, bool paper,
                                          int* count) {
  const std::vector<std::string> methods = over.empty() ? std::vector<std::string>{method} : over;
  // Sequences on which every method of `methods` has a successful result.
  std::map<int, int> ok;
  for (const auto& r : table.results)
    if (r.task == task && r.input == input && r.failure.empty() &&
        std::find(methods.begin(), methods.end(), r.method) != methods.end())
      ++ok[r.sequence];
  std::vector<MetricValues> v;
  for (const auto& r : table.results)
    if (r.task == task && r.input == input && r.method == method && r.failure.empty() &&
        ok[r.sequence] == static_cast<int>(methods.size()) &&
        (motion.empty() || data.sequences[r.sequence].motion == motion))
      v.push_back(paper ? r.paper : r.mean);
  if (count) *count = static_cast<int>(v.size());
  if (v.empty()) return std::nullopt;
  return mean_metrics(v);
}

int sequence_failures(const SequenceTable& table, const std::string& task, const std::string& input,
                      const std::string& method) {
  int n = 0;
  for (const auto& r : table.results)
    n += r.task == task && r.input == input && r.method == method && !r.failure.empty();
  return n;
}

// ---- Table 3 -------------------------------------------------------------------------------

std::string machine_version() { return BARESA_VERSION; }

MachineInfo machine_info(const std::string& device) {
  MachineInfo m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) m.cpu = line.substr(colon + 2);
      break;
    }
  if (m.cpu.empty()) m.cpu = "unknown CPU";
  m.cores = std::thread::hardware_concurrency();
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  try {
    const auto& d = cl::Context::get(device).device();
    m.device = d.name + " (" + d.platform_name + ", " + d.version + ")";
  } catch (const std::exception& e) {
    m.device = std::string("no OpenCL device: ") + e.what();
  }
#if defined(__clang__)
  m.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  m.compiler = "gcc " __VERSION__;
#else
  m.compiler = "unknown compiler";
#endif
  m.version = BARESA_VERSION;
  return m;
}

std::vector<TimingRow> timing_table(const RegistrationTable& registration,
                                    const SequenceTable& sequences,
                                    const std::vector<TimingRow>& extra) {
  std::vector<TimingRow> rows = extra;
  auto add = [&](const std::string& task, const std::string& method, double s) {
    for (auto& r : rows)
      if (r.task == task && r.method == method) {
        ++r.count;
        r.total_seconds += s;
        r.mean_seconds = r.total_seconds / r.count;
        return;
      }
    rows.push_back({task, method, 1, s, s, ""});
  };
  for (const auto& r : registration.results)
    if (r.failure.empty()) add("registration (Table 1)", r.method, r.seconds);
  for (const auto& r : sequences.results)
    if (r.failure.empty()) add(r.task + " from " + r.input + " (Table 2)", r.method, r.seconds);
  // The paper's Table 3 (BaRe-ESA on a GeForce GTX 2070, D-FAUST): training < 1 h, retrieval
  // 160 s, interpolation 91 s with the codes known, 160 s without.
  for (auto& r : rows) {
    if (r.method.rfind("BaRe-ESA", 0) != 0) continue;
    if (r.task.rfind("training", 0) == 0) r.paper = "< 1 h";
    else if (r.task == "registration (Table 1)" && r.method == "BaRe-ESA latent fit") r.paper = "160 s";
    else if (r.task == "interpolation from ground truth (Table 2)") r.paper = "91 s (codes known)";
    else if (r.task == "interpolation from scans (Table 2)") r.paper = "160 s (codes retrieved)";
  }
  return rows;
}

// ---- Table 4 -------------------------------------------------------------------------------

std::vector<ComparisonRow> model_comparison_table(const EvalData& data, const SequenceTable& table,
                                                  const std::vector<std::string>& methods) {
  std::vector<ComparisonRow> rows;
  for (const std::string input : {"ground truth", "scans"})
    for (const std::string task : {"interpolation", "extrapolation"}) {
      bool any = false;
      for (const auto& r : table.results) any = any || (r.task == task && r.input == input);
      if (!any) continue;
      for (const auto& m : methods) {
        ComparisonRow row;
        row.task = task;
        row.input = input;
        row.method = m;
        row.failed = sequence_failures(table, task, input, m);
        if (const auto mean = sequence_mean(data, table, task, m, {}, input, methods, false, &row.sequences))
          row.mean = *mean;
        else
          row.mean.hausdorff = row.mean.chamfer = row.mean.sqrt_varifold = row.mean.varifold =
              row.mean.chamfer_squared = std::numeric_limits<double>::quiet_NaN();
        rows.push_back(row);
      }
    }
  return rows;
}

// ---- transfer ------------------------------------------------------------------------------

std::vector<TransferResult> transfer_table(const EvalData& data, const LatentModel& model,
                                           const CompareOptions& options, CellStore* store) {
  std::vector<TransferResult> out;
  const auto t_stage = std::chrono::steady_clock::now();
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const EvalSequence& seq = data.sequences[s];
    if (seq.transfer_truth.empty()) continue;
    const int n = static_cast<int>(seq.truth.size());
    for (const std::string method :
         {"BaRe-ESA transfer", "target held still", "floor (projection of the truth)"}) {
      const std::string key = "transfer/" + std::to_string(s) + "/" + method;
      const nlohmann::json cell = method_cell(store, key, [&]() {
        nlohmann::json cell = {{"frames", nlohmann::json::array()}};
        // The source motion's codes (least-squares, template connectivity) carried onto the
        // target's code in frame 0: α'_t = β + (α_t − α_0).
        PathCodes motion;
        for (const auto& m : seq.truth) motion.push_back(model.encode(m.V));
        const Eigen::VectorXd beta = model.encode(seq.transfer_truth[0].V);
        PathCodes pred;
        if (method == "BaRe-ESA transfer") pred = transfer_motion(model, motion, beta);
        else if (method == "target held still") pred.assign(n, beta);
        else
          for (const auto& m : seq.transfer_truth) pred.push_back(model.encode(m.V));
        for (int k = 1; k < n; ++k)
          cell["frames"].push_back(metrics_json(measure(model.decode_mesh(pred[k]), seq.transfer_truth[k], options)));
        return cell;
      });
      TransferResult r;
      r.sequence = static_cast<int>(s);
      r.method = method;
      if (cell.contains("failure")) r.failure = cell["failure"].get<std::string>();
      else {
        for (const auto& f : cell["frames"]) r.per_frame.push_back(metrics_from_json(f));
        r.mean = mean_metrics(r.per_frame);
      }
      progress("eval: transfer of " + seq.motion + " (" + method + "): " +
               (r.failure.empty() && r.mean.vertex_error ? one_decimal(1e3 * *r.mean.vertex_error) + " mm"
                                                         : "FAILED: " + r.failure) +
               " [" + one_decimal(seconds_since(t_stage)) + " s]");
      out.push_back(std::move(r));
    }
  }
  return out;
}

std::vector<std::string> failed_cells(const Report& report, const EvalData& data) {
  std::vector<std::string> out;
  for (const auto& r : report.table1.results)
    if (!r.failure.empty()) out.push_back("Table 1: " + r.method + " on " + data.scans[r.scan].label + ": " + r.failure);
  for (const auto& r : report.table2.results)
    if (!r.failure.empty())
      out.push_back("Table 2: " + r.method + " " + r.task + " of " + sequence_label(data.sequences[r.sequence]) +
                    " from " + r.input + ": " + r.failure);
  for (const auto& r : report.transfer)
    if (!r.failure.empty())
      out.push_back("transfer: " + r.method + " of " + data.sequences[r.sequence].motion + ": " + r.failure);
  if (report.generation && !report.generation->failure.empty())
    out.push_back("generation: " + report.generation->failure);
  return out;
}

}  // namespace baresa::eval
