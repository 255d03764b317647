#include "cli/latent_cli.hpp"

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/batch_files.hpp>
#include <baresa/model/code_files.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace baresa::cli {

namespace fs = std::filesystem;
using nlohmann::json;

RegistrationOptions registration_options(Args& args, const CommonOptions& common) {
  RegistrationOptions ro;
  ro.schedule = load_latent_schedule(args.option("--schedule", latent_schedule_names().front()));
  const long long points = args.integer("--points", 5);
  if (points < 2 || points > 100) throw UsageError("--points must be in 2..100");
  ro.steps = static_cast<int>(points);
  ro.alignment = pre_alignment_from_string(args.option("--align", "rigid"));
  ro.truncate = !args.flag("--no-truncate");
  ro.progress = !common.quiet;
  ro.varifold_compute.device = common.device;
  ro.h2_compute.device = common.device;
  return ro;
}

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
  if (fs::is_directory(p)) return true;
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".npy";
}

Eigen::VectorXd code_from_path(const std::string& path, const LatentModel& model) {
  if (fs::is_directory(path)) {
    const std::string c = (fs::path(path) / "code.npy").string();
    if (!fs::exists(c)) throw InputError(path + ": folder without code.npy (not a registration)");
    return read_code(c, model);
  }
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  return read_code(path, model);
}

std::string strip_name(int i, const char* prefix, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%03d.%s", prefix, i, ext);
  return name;
}

json write_registration(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                        const Mesh& scan, const std::string& scan_path, const std::string& model_path, bool png) {
  const fs::path d(dir);
  json files = json::array();
  const Mesh registered = r.registered_in_scan_frame();
  write_mesh((d / "registered.obj").string(), registered);
  files.push_back("registered.obj");
  write_code((d / "code.npy").string(), r.code);
  files.push_back("code.npy");
  const SimilarityTransform back = r.scan_to_model.inverse();
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.obj", i);
    write_mesh((d / name).string(), Mesh{back.apply(r.vertices[i]), r.faces});
    files.push_back(name);
  }
  const FitMetrics fm = fit_metrics(registered, scan);
  const Eigen::VectorXd dist = distances_to_surface(registered.V, scan);
  if (png) {
    RenderOptions ro;
    ro.width = 800;
    ro.height = 520;
    ro.view = "front";
    ro.colorbar = true;
    const double hi = std::max(0.005, dist.maxCoeff() > 0 ? dist.maxCoeff() * 0.5 : 0.01);
    ro.colorbar_range = {0.0, hi};
    write_png((d / "compare.png").string(),
              render({scan, registered}, ro, {VertexColors(), colormap(dist, 0.0, hi)}));
    files.push_back("compare.png");
  }
  json stages = json::array();
  for (const auto& s : r.stages)
    stages.push_back({{"index", s.index},
                      {"sigma", s.sigma},
                      {"lambda", s.stage.lambda},
                      {"kernel", to_string(s.stage.kernel)},
                      {"N", s.num_points},
                      {"energy", s.energy},
                      {"data", s.data},
                      {"objective", s.objective},
                      {"gradient_norm", s.gradient_norm},
                      {"iterations", s.iterations},
                      {"evaluations", s.evaluations},
                      {"stop", s.stop_reason},
                      {"seconds", s.seconds}});
  json doc;
  doc["scan"] = scan_path;
  doc["model"] = model_path;
  doc["code"] = std::vector<double>(r.code.data(), r.code.data() + r.code.size());
  doc["pose_dims"] = model.pose_dims();
  doc["shape_dims"] = model.shape_dims();
  doc["N"] = r.path.size();
  doc["energy"] = r.energy;
  doc["terms"] = {{"a0", r.terms.a0}, {"a1", r.terms.a1}, {"b1", r.terms.b1},
                  {"c1", r.terms.c1}, {"d1", r.terms.d1}, {"a2", r.terms.a2}};
  doc["varifold"] = fm.varifold;
  doc["sqrt_varifold"] = fm.sqrt_varifold;
  doc["varifold_sigma"] = 0.025;
  doc["chamfer"] = fm.chamfer;
  doc["chamfer_squared"] = fm.chamfer_squared;
  doc["chamfer_samples"] = fm.samples;
  doc["mean_distance_to_scan"] = dist.mean();
  doc["stages"] = stages;
  doc["alignment"] = nullptr;
  if (r.alignment) {
    const auto& g = r.scan_to_model;
    json R = json::array();
    for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
    doc["alignment"] = {{"scan_to_model_rotation", R},
                        {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
                        {"scale", g.scale},
                        {"sigma", r.alignment->sigma},
                        {"data_before", r.alignment->distance_before},
                        {"data_after", r.alignment->distance_after},
                        {"seconds", r.alignment_seconds}};
  }
  doc["device"] = r.device;
  doc["seconds"] = r.seconds;
  files.push_back("result.json");
  doc["files"] = files;
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  return doc;
}

std::vector<BatchItem> collect_scans(const std::vector<std::string>& inputs) {
  std::vector<BatchItem> items;
  auto is_mesh = [](const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    const std::string stem = p.stem().string();
    const bool gt = stem.size() > 13 && stem.compare(stem.size() - 13, 13, "_registration") == 0;
    return (ext == ".obj" || ext == ".ply") && !gt;
  };
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file() && is_mesh(e.path())) found.push_back(e.path());
      std::sort(found.begin(), found.end());
      for (const auto& p : found) items.push_back({p.string(), p.stem().string()});
    } else {
      items.push_back({in, fs::path(in).stem().string()});
    }
  }
  std::vector<std::string> names;
  for (const auto& it : items) names.push_back(it.name);
  std::sort(names.begin(), names.end());
  if (std::adjacent_find(names.begin(), names.end()) != names.end())
    throw UsageError("two scans share the name '" + *std::adjacent_find(names.begin(), names.end()) +
                     "' (their output folders would collide)");
  return items;
}

std::pair<int, int> shard_from(const std::optional<std::string>& shard) {
  auto parse = [](const std::string& text, const std::string& what) {
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || v < 0) throw UsageError(what + ": '" + text + "' is not a count");
    return static_cast<int>(v);
  };
  if (shard) {
    const auto slash = shard->find('/');
    if (slash == std::string::npos) throw UsageError("--shard must be I/N (e.g. 0/4)");
    const int i = parse(shard->substr(0, slash), "--shard");
    const int n = parse(shard->substr(slash + 1), "--shard");
    if (n < 1 || i >= n) throw UsageError("--shard I/N needs 0 <= I < N");
    return {i, n};
  }
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (id && count) {
    int i = parse(id, "SLURM_ARRAY_TASK_ID");
    if (const char* mn = std::getenv("SLURM_ARRAY_TASK_MIN")) i -= parse(mn, "SLURM_ARRAY_TASK_MIN");
    const int n = parse(count, "SLURM_ARRAY_TASK_COUNT");
    if (n < 1 || i < 0 || i >= n) throw UsageError("SLURM_ARRAY_TASK_ID/COUNT out of range");
    return {i, n};
  }
  return {0, 1};
}

namespace {

std::string host_name() {
  char h[256] = {0};
  if (::gethostname(h, sizeof h - 1) != 0) return "unknown";
  return h;
}

// Exclusive create of the claim file; a claim left by a dead process on this host is
// taken over. Returns "" when claimed, else who holds it.
std::string claim(const std::string& path) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      const std::string text = claim_text(host_name(), ::getpid());
      const ssize_t w = ::write(fd, text.data(), text.size());
      ::close(fd);
      if (w != static_cast<ssize_t>(text.size())) {
        ::unlink(path.c_str());
        throw InputError(path + ": cannot write claim");
      }
      return "";
    }
    if (errno != EEXIST) throw InputError(path + ": cannot create claim: " + std::strerror(errno));
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const ClaimRecord holder = parse_claim(text.str());
    const std::string& host = holder.host;
    const long long pid = holder.pid;
    // Dead: no such process, or a zombie nobody has reaped yet.
    bool dead = false;
    if (host == host_name() && pid > 0) {
      if (::kill(static_cast<pid_t>(pid), 0) != 0) dead = errno == ESRCH;
      else {
        std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
        std::string line;
        std::getline(stat, line);
        const auto close = line.rfind(')');
        dead = close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
      }
    }
    const bool stale = dead;
    if (!stale) return host.empty() ? std::string("another process") : host + " pid " + std::to_string(pid);
    progress("register: taking over the stale claim " + path + " (process " + std::to_string(pid) + " is gone)");
    ::unlink(path.c_str());
  }
  return "another process";
}

}  // namespace

BatchOutcome register_one(const LatentModel& model, const LatentContext& context, const BatchItem& item,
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
  const std::string claim_path = (fs::path(out_dir) / (item.name + ".claim")).string();
  const std::string holder = claim(claim_path);
  if (!holder.empty()) {
    o.status = "skipped (claimed by " + holder + ")";
    return o;
  }
  struct Release {
    std::string p;
    ~Release() { ::unlink(p.c_str()); }
  } release{claim_path};
  if (fs::exists(result)) {  // finished between the check and the claim
    o.status = "skipped (finished)";
    return o;
  }
  try {
    const Mesh scan = read_mesh(item.scan);
    validate(scan, item.scan);
    if (scan.F.rows() == 0) throw InputError(item.scan + ": no faces");
    RegistrationOptions ro = options;
    ro.label = "register " + item.name;
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError(dir.string() + ": cannot create output directory");
    o.result = write_registration(dir.string(), model, r, scan, item.scan, model_path, png);
    o.status = "done";
  } catch (const InputError& e) {
    o.status = std::string("failed: ") + e.what();
  }
  return o;
}

json write_summary(const std::string& out_dir, const std::vector<BatchItem>& items) {
  json rows = json::array();
  std::ostringstream csv;
  csv << "name,scan,status,pose_dims,shape_dims,energy,varifold,sqrt_varifold,chamfer,seconds\n";
  int done = 0;
  for (const auto& it : items) {
    const fs::path r = fs::path(out_dir) / it.name / "result.json";
    json row = {{"name", it.name}, {"scan", it.scan}};
    if (!fs::exists(r)) {
      row["status"] = "pending";
      csv << it.name << "," << it.scan << ",pending,,,,,,,\n";
      rows.push_back(row);
      continue;
    }
    ResultRecord rec;
    try {
      rec = read_result_record(r.string());
    } catch (const InputError&) {
      row["status"] = "unreadable";
      csv << it.name << "," << it.scan << ",unreadable,,,,,,,\n";
      rows.push_back(row);
      continue;
    }
    ++done;
    row["status"] = "done";
    row["pose_dims"] = rec.pose_dims;
    row["shape_dims"] = rec.shape_dims;
    row["energy"] = rec.energy;
    row["varifold"] = rec.varifold;
    row["sqrt_varifold"] = rec.sqrt_varifold;
    row["chamfer"] = rec.chamfer;
    row["seconds"] = rec.seconds;
    csv << it.name << "," << it.scan << ",done," << rec.pose_dims << "," << rec.shape_dims << "," << rec.energy
        << "," << rec.varifold << "," << rec.sqrt_varifold << "," << rec.chamfer << "," << rec.seconds << "\n";
    rows.push_back(row);
  }
  json summary = {{"scans", items.size()}, {"done", done}, {"rows", rows}};
  write_file_atomically((fs::path(out_dir) / "summary.csv").string(), csv.str());
  write_file_atomically((fs::path(out_dir) / "summary.json").string(), summary.dump(2) + "\n");
  return summary;
}

}  // namespace baresa::cli
