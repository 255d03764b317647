// Tables 1-4 of the evaluation report and the vertex-space methods.
#include <baresa/cl/compute_choice.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/schedule.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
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
}  // namespace

MetricValues measure(const Mesh& result, const Mesh& reference, const CompareOptions& options) {
  const Comparison c = compare_meshes(result, reference, options);
  MetricValues m;
  if (c.vertex) m.mse = c.vertex->mse;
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
  bool all_mse = true;
  double mse = 0.0;
  for (const auto& v : values) {
    m.hausdorff += v.hausdorff;
    m.chamfer += v.chamfer;
    m.chamfer_squared += v.chamfer_squared;
    m.varifold += v.varifold;
    m.sqrt_varifold += v.sqrt_varifold;
    if (v.mse) mse += *v.mse; else all_mse = false;
  }
  const double n = static_cast<double>(values.size());
  m.hausdorff /= n;
  m.chamfer /= n;
  m.chamfer_squared /= n;
  m.varifold /= n;
  m.sqrt_varifold /= n;
  if (all_mse) m.mse = mse / n;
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
  return {"match (vertex space)", [template_mesh, o](const Mesh& scan) {
            const MatchResult r = match(template_mesh, scan, o);
            return r.mesh(r.path.size() - 1);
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
    o.steps = n > 3 ? std::vector<int>{3, n} : std::vector<int>{n};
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
                                     const CompareOptions& options) {
  RegistrationTable t;
  for (const auto& m : methods) t.methods.push_back(m.name);
  for (size_t s = 0; s < data.scans.size(); ++s)
    for (const auto& m : methods) {
      progress("eval: Table 1, " + m.name + " on " + data.scans[s].label);
      RegistrationResult r;
      r.scan = static_cast<int>(s);
      r.method = m.name;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        r.registration = m.run(data.scans[s].scan);
      } catch (const Error& e) {  // a method that fails on one scan is reported, not fatal
        t.failures.push_back(m.name + " on " + data.scans[s].label + ": " + e.what());
        progress("eval: " + t.failures.back());
        continue;
      }
      r.seconds = seconds_since(t0);
      r.metrics = measure(r.registration, data.scans[s].scan, options);
      // MSE against the ground-truth registration (template connectivity).
      const auto v = vertex_errors(r.registration, data.scans[s].truth);
      r.metrics.mse = v ? std::optional<double>(v->mse) : std::nullopt;
      t.results.push_back(std::move(r));
    }
  return t;
}

// ---- Table 2 -------------------------------------------------------------------------------

SequenceTable sequence_table(const EvalData& data, const std::vector<SequenceMethod>& methods,
                             const CompareOptions& options) {
  SequenceTable t;
  for (const auto& m : methods) t.methods.push_back(m.name);
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const EvalSequence& seq = data.sequences[s];
    const int n = static_cast<int>(seq.truth.size());
    for (const auto& m : methods)
      for (const std::string task : {"interpolation", "extrapolation"}) {
        const SequencePredictor& run = task == "interpolation" ? m.interpolate : m.extrapolate;
        if (!run) continue;
        progress("eval: Table 2, " + m.name + " " + task + " of " + seq.motion + " id" +
                 std::to_string(seq.identity));
        SequenceResult r;
        r.sequence = static_cast<int>(s);
        r.task = task;
        r.method = m.name;
        const auto t0 = std::chrono::steady_clock::now();
        try {
          r.path = task == "interpolation" ? run(seq.truth.front(), seq.truth.back(), n)
                                           : run(seq.truth[0], seq.truth[1], n);
        } catch (const Error& e) {  // e.g. a shooting step that does not converge
          t.failures.push_back(m.name + " " + task + " of " + seq.motion + " id" +
                               std::to_string(seq.identity) + ": " + e.what());
          progress("eval: " + t.failures.back());
          continue;
        }
        r.seconds = seconds_since(t0);
        if (static_cast<int>(r.path.size()) != n)
          throw InputError("eval: method '" + m.name + "' returned " +
                           std::to_string(r.path.size()) + " frames for " + std::to_string(n));
        // The frames that were not given to the method.
        const int first = task == "interpolation" ? 1 : 2;
        const int last = task == "interpolation" ? n - 2 : n - 1;
        for (int k = first; k <= last; ++k) {
          r.compared.push_back(k);
          r.per_frame.push_back(measure(r.path[k], seq.truth[k], options));
        }
        r.mean = mean_metrics(r.per_frame);
        t.results.push_back(std::move(r));
      }
  }
  return t;
}

std::optional<MetricValues> sequence_mean(const EvalData& data, const SequenceTable& table,
                                          const std::string& task, const std::string& method,
                                          const std::string& motion) {
  std::vector<MetricValues> v;
  for (const auto& r : table.results)
    if (r.task == task && r.method == method &&
        (motion.empty() || data.sequences[r.sequence].motion == motion))
      v.push_back(r.mean);
  if (v.empty()) return std::nullopt;
  return mean_metrics(v);
}

// ---- Table 3 -------------------------------------------------------------------------------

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
    rows.push_back({task, method, 1, s, s});
  };
  for (const auto& r : registration.results) add("registration (Table 1)", r.method, r.seconds);
  for (const auto& r : sequences.results) add(r.task + " (Table 2)", r.method, r.seconds);
  return rows;
}

// ---- Table 4 -------------------------------------------------------------------------------

std::vector<ComparisonRow> model_comparison_table(const EvalData& data, const SequenceTable& table,
                                                  const std::vector<std::string>& methods) {
  std::vector<ComparisonRow> rows;
  for (const std::string task : {"interpolation", "extrapolation"})
    for (const auto& m : methods)
      if (const auto mean = sequence_mean(data, table, task, m)) {
        int count = 0;
        for (const auto& r : table.results) count += r.task == task && r.method == m;
        rows.push_back({task, m, *mean, count});
      }
  return rows;
}

}  // namespace baresa::eval
