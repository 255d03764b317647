#include <baresa/synth/dataset_folders.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

namespace baresa::synth {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Output {
  std::string dir;     // the folder written into
  std::string format;  // "ply" | "obj"
  json files = json::array();

  std::string mesh(const std::string& rel, const Mesh& m) {
    write(rel + "." + format, [&](const std::string& p) { write_mesh(p, m); });
    return rel + "." + format;
  }
  std::string npy(const std::string& rel, const NpyArray& a) {
    write(rel, [&](const std::string& p) { write_npy(p, a); });
    return rel;
  }
  template <class F>
  void write(const std::string& rel, F&& fn) {
    const fs::path p = fs::path(dir) / rel;
    fs::create_directories(p.parent_path());
    fn(p.string());
    files.push_back(rel);
  }
};

NpyArray array_of(const std::vector<std::int64_t>& shape, std::vector<double> data) {
  NpyArray a;
  a.shape = shape;
  a.type = NpyType::Float64;
  a.data = std::move(data);
  return a;
}

std::vector<double> flat(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

BodySource open(const DatasetOptions& c) {
  progress("synth: opening body " + c.body + (c.body == "mannequin" ? " (" + std::to_string(c.resolution) + " vertices)" : ""));
  BodySource b = open_body(c.body, c.lowres, c.resolution);
  progress("synth: " + b.model.name + ": " + std::to_string(b.model.output_faces().maxCoeff() + 1) + " output vertices, " +
           std::to_string(b.model.num_joints()) + " joints, " + std::to_string(b.model.num_shapes()) + " shape parameters");
  return b;
}

json body_json(const DatasetOptions& c, const BodySource& b) {
  return {{"body", c.body},
          {"model", b.model.name},
          {"lowres", c.lowres},
          {"resolution", b.mannequin ? json(c.resolution) : json(nullptr)},
          {"vertices", b.model.output_faces().maxCoeff() + 1},
          {"faces", b.model.output_faces().rows()},
          {"shape_names", b.model.shape_names},
          {"joint_names", b.model.skeleton.names},
          {"joint_parents", b.model.skeleton.parents}};
}

// all | train | test | a,b,... (BodySource::motion_selection: the body's own split).
std::vector<std::string> motion_list(const std::string& arg, const BodySource& b) {
  return b.motion_selection(arg);
}

json coeffs_json(const Eigen::VectorXd& c) { return std::vector<double>(c.data(), c.data() + c.size()); }

// Writes the manifest (listing itself last) and returns the files and the summary.
DatasetSummary finish(Output& out, json manifest, const json& summary) {
  out.files.push_back("manifest.json");
  manifest["files"] = out.files;
  write_file_atomically((fs::path(out.dir) / "manifest.json").string(), manifest.dump(1) + "\n");
  return {out.files.get<std::vector<std::string>>(), summary};
}
constexpr int max_count = 100000;  // identities, scans
constexpr int max_frames = 1000000;

}  // namespace

void check_dataset_options(const DatasetOptions& c) {
  if (c.body == "mannequin") check_integer_range("synth", "resolution", c.resolution, 500, 100000);
}

void check_sequence_set_options(const SequenceSetOptions& o) {
  check_integer_range("synth", "count", o.count, 1, max_count);
  check_integer_range("synth", "random_motions", o.random_motions, 0, 100000);
  check_positive("synth", "fps", o.fps);
  check_integer_range("synth", "frames", o.frames, 0, max_frames);
}

void check_identity_set_options(const IdentitySetOptions& o) { check_integer_range("synth", "count", o.count, 1, max_count); }

void check_scan_set_options(const ScanSetOptions& o) {
  check_integer_range("synth", "count", o.count, 1, max_count);
  check_non_negative("synth", "noise_mm", o.noise_mm);
  check_integer_range("synth", "holes", o.holes, 0, max_scan_holes);
  check_positive("synth", "hole_radius", o.hole_radius);
  check_integer_range("synth", "cameras", o.cameras, 1, 64);
  check_positive("synth", "voxel", o.voxel);
}

void check_export_options(const ExportOptions& o) {
  check_positive("synth", "fps", o.fps);
  check_integer_range("synth", "frames", o.frames, 0, max_frames);
}

DatasetSummary write_sequence_set(const std::string& dir, const DatasetOptions& c, const SequenceSetOptions& o) {
  check_dataset_options(c);
  check_sequence_set_options(o);
  Output out{dir, c.format};
  const int identities = o.count, random_motions = o.random_motions, frames = o.frames;
  const std::string& motions_arg = o.motions;
  const double fps = o.fps;
  if (random_motions > 0 && c.body == "mannequin")
    throw UsageError("random_motions needs a MakeHuman-format body folder (the pose sampler works on its cmu_mb rig)");
  if (motions_arg == "none" && random_motions == 0) throw UsageError("motions none needs random_motions > 0");
  const BodySource b = open(c);
  const auto motions = motions_arg == "none" ? std::vector<std::string>{} : motion_list(motions_arg, b);
  for (const auto& m : motions) b.motion(m, fps, 1);  // validate names before writing anything
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(b.model.num_shapes());
  json manifest = {{"command", "sequences"}, {"seed", c.seed}, {"fps", fps}, {"format", c.format}};
  manifest.update(body_json(c, b));
  manifest["template"] = out.mesh("template", b.model.output_mesh(b.model.rest.V));
  JointArray J0 = b.model.shaped_joints(zero);
  manifest["template_joints"] = out.npy("template_joints.npy", array_of({J0.rows(), 3}, flat(J0)));

  DeterministicRandom rng(c.seed);
  std::vector<Eigen::VectorXd> shapes;
  for (int i = 0; i < identities; ++i) shapes.push_back(sample_shape(rng, b.model.num_shapes()));
  std::vector<double> all;
  for (const auto& s : shapes) all.insert(all.end(), s.data(), s.data() + s.size());
  manifest["shapes"] = out.npy("shapes.npy", array_of({identities, b.model.num_shapes()}, all));

  std::vector<Motion> loaded;
  for (const auto& m : motions) loaded.push_back(b.motion(m, fps, frames));
  json random_names = json::array();
  if (random_motions > 0) {
    progress("synth: drawing " + std::to_string(random_motions) + " random motions (seed " + std::to_string(c.seed) + ")");
    const PoseSampler sampler = PoseSampler::open(b.spec);
    for (auto& m : sampler.motions(c.seed, random_motions, fps)) {
      random_names.push_back(m.name);
      loaded.push_back(frames > 0 ? resample(m, fps, frames) : std::move(m));
    }
  }
  manifest["random_motions"] = random_names;
  long long meshes = 0;
  json ids = json::array();
  for (int i = 0; i < identities; ++i) {
    char id[32];
    std::snprintf(id, sizeof id, "id%03d", i);
    json ident = {{"index", i}, {"name", id}, {"shape_coefficients", coeffs_json(shapes[i])}};
    json seqs = json::array();
    for (const auto& mo : loaded) {
      progress("synth: " + std::string(id) + " " + mo.name + " (" + std::to_string(mo.num_frames()) + " frames)");
      const std::string dir = std::string(id) + "/" + mo.name;
      json files = json::array();
      const int nJ = b.model.num_joints();
      std::vector<double> rot, root, joints;
      for (int f = 0; f < mo.num_frames(); ++f) {
        const PosedBody pb = pose_body(b.model, shapes[i], mo.frames[f]);
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%04d", f);
        files.push_back(out.mesh(dir + name, pb.mesh));
        const auto& p = mo.frames[f];
        rot.insert(rot.end(), p.rotations.data(), p.rotations.data() + p.rotations.size());
        root.insert(root.end(), p.translation.data(), p.translation.data() + 3);
        joints.insert(joints.end(), pb.joints.data(), pb.joints.data() + pb.joints.size());
        ++meshes;
      }
      const std::int64_t n = mo.num_frames();
      json seq = {{"motion", mo.name}, {"fps", mo.fps}, {"frames", n}, {"meshes", files}};
      seq["rotations"] = out.npy(dir + "/rotations.npy", array_of({n, nJ, 3}, rot));
      seq["root_translation"] = out.npy(dir + "/root.npy", array_of({n, 3}, root));
      seq["joints"] = out.npy(dir + "/joints.npy", array_of({n, nJ, 3}, joints));
      seqs.push_back(seq);
    }
    ident["sequences"] = seqs;
    ids.push_back(ident);
  }
  manifest["identities"] = ids;
  return finish(out, manifest, {{"command", "sequences"}, {"count", identities}, {"motions", motions},
                                   {"random_motions", random_names}, {"meshes", meshes}});
}

namespace {

// "NAME" or "NAME:FRAME"; "rest" = all rotations zero.
Pose named_pose(const BodySource& b, const std::string& spec, std::string& motion, int& frame) {
  motion = spec, frame = 0;
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    motion = spec.substr(0, colon);
    const std::string text = spec.substr(colon + 1);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE)
      throw UsageError("pose: the frame of '" + spec + "' is not an integer");
    frame = v < INT_MIN || v > INT_MAX ? -1 : static_cast<int>(v);  // -1: out of range below
  }
  if (motion == "rest") return rest_pose(b.model.num_joints());
  const Motion mo = b.motion(motion, 60.0);
  if (frame < 0 || frame >= mo.num_frames())
    throw UsageError("pose " + spec + ": frame out of range (the motion has " + std::to_string(mo.num_frames()) + " frames)");
  return mo.frames[frame];
}

}  // namespace

DatasetSummary write_identity_set(const std::string& dir, const DatasetOptions& c, const IdentitySetOptions& o) {
  check_dataset_options(c);
  check_identity_set_options(o);
  Output out{dir, c.format};
  const int count = o.count;
  const std::string& pose_spec = o.pose;
  const BodySource b = open(c);
  std::string motion;
  int frame = 0;
  const Pose pose = named_pose(b, pose_spec, motion, frame);
  json manifest = {{"command", "identities"}, {"seed", c.seed}, {"format", c.format}, {"pose", {{"motion", motion}, {"frame", frame}}}};
  manifest.update(body_json(c, b));
  const int nJ = b.model.num_joints();
  manifest["pose"]["rotations"] = out.npy("pose_rotations.npy", array_of({nJ, 3}, flat(pose.rotations)));
  manifest["pose"]["root_translation"] = out.npy("pose_root.npy", array_of({3}, {pose.translation.x(), pose.translation.y(), pose.translation.z()}));
  DeterministicRandom rng(c.seed);
  std::vector<double> all, joints;
  json ids = json::array();
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd s = sample_shape(rng, b.model.num_shapes());
    const PosedBody pb = pose_body(b.model, s, pose);
    char name[32];
    std::snprintf(name, sizeof name, "identity_%03d", i);
    ids.push_back({{"index", i}, {"mesh", out.mesh(name, pb.mesh)}, {"shape_coefficients", coeffs_json(s)}});
    all.insert(all.end(), s.data(), s.data() + s.size());
    joints.insert(joints.end(), pb.joints.data(), pb.joints.data() + pb.joints.size());
    progress("synth: identity " + std::to_string(i + 1) + "/" + std::to_string(count));
  }
  manifest["shapes"] = out.npy("shapes.npy", array_of({count, b.model.num_shapes()}, all));
  manifest["joints"] = out.npy("joints.npy", array_of({count, nJ, 3}, joints));
  manifest["identities"] = ids;
  return finish(out, manifest, {{"command", "identities"}, {"count", count}});
}

std::vector<std::string> bound_topologies(const std::string& dir) {
  std::vector<std::string> names;
  for (const std::string sub : {"", "alt"}) {
    std::error_code ec;
    const fs::path d = sub.empty() ? fs::path(dir) : fs::path(dir) / sub;
    for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string f = it->path().filename().string();
      const std::string tail = "_binding_faces.npy";
      if (f.size() <= tail.size() || f.compare(f.size() - tail.size(), tail.size(), tail) != 0) continue;
      const std::string prefix = f.substr(0, f.size() - tail.size());
      if (fs::exists(d / (prefix + ".obj"))) names.push_back(sub.empty() ? prefix : sub + "/" + prefix);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

// A scan on one of a MakeHuman-format model's bound topologies (alt/NAME, template_low)
// instead of iso-surface re-meshing: the binding applied to the posed template gives the
// scan's vertices (exact correspondences: the binding's face and barycentrics), then the
// scan simulator's steps after meshing (scan_meshed_surface): partial view, holes, clean-up,
// noise along normals.
ScanResult topology_scan(const Mesh& posed_template, const SurfaceBinding& binding, const ScanOptions& so) {
  const Mesh surface{binding.apply(posed_template.V, posed_template.F), binding.output_faces};
  return scan_meshed_surface(surface, binding.faces, binding.bary, so);
}

}  // namespace

DatasetSummary write_scan_set(const std::string& dir, const DatasetOptions& c, const ScanSetOptions& o) {
  check_dataset_options(c);
  check_scan_set_options(o);
  Output out{dir, c.format};
  const int count = o.count, holes = o.holes, cameras = o.cameras;
  const double noise_mm = o.noise_mm, voxel = o.voxel, hole_radius = o.hole_radius;
  const bool partial = o.partial;
  const std::string &motions_arg = o.motions, &topology = o.topology;
  // The topology is checked before the body is opened (building the mannequin takes seconds).
  if (!topology.empty()) {
    if (c.body == "mannequin" || c.lowres)
      throw UsageError("topology needs a full-resolution MakeHuman-format body folder (not lowres)");
    const std::vector<std::string> known = bound_topologies(c.body);
    if (std::find(known.begin(), known.end(), topology) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw UsageError("topology: no bound topology '" + topology + "' in " + c.body + " (" +
                       (list.empty() ? std::string("it has none") : "expected one of " + list) + ")");
    }
  }
  const BodySource b = open(c);
  std::optional<SurfaceBinding> binding;
  if (!topology.empty()) binding = load_makehuman_binding(b.spec, topology, b.model.rest.F.rows());
  const auto motions = motion_list(motions_arg, b);
  std::vector<Motion> loaded;
  for (const auto& m : motions) loaded.push_back(b.motion(m, 60.0));
  json manifest = {{"command", "scans"}, {"seed", c.seed}, {"format", c.format},
                   {"scan_options", {{"noise_mm", noise_mm}, {"holes", holes}, {"hole_radius", hole_radius}, {"partial", partial},
                                     {"cameras", cameras}, {"voxel", voxel},
                                     {"topology", topology.empty() ? json("isosurface") : json(topology)}}}};
  manifest.update(body_json(c, b));
  DeterministicRandom rng(c.seed);
  const int nJ = b.model.num_joints();
  json scans = json::array();
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd s = sample_shape(rng, b.model.num_shapes());
    const Motion& mo = loaded[rng.below(loaded.size())];
    const int frame = static_cast<int>(rng.below(static_cast<std::uint64_t>(mo.num_frames())));
    const std::uint64_t scan_seed = c.seed * 1000003ULL + static_cast<std::uint64_t>(i) + 1;
    const PosedBody pb = pose_body(b.model, s, mo.frames[frame]);
    ScanOptions so;
    so.voxel = voxel;
    so.noise = noise_mm / 1000.0;
    so.holes = holes;
    so.hole_radius = hole_radius;
    so.partial = partial;
    so.cameras = cameras;
    so.seed = scan_seed;
    const ScanResult sr = binding ? topology_scan(pb.mesh, *binding, so) : simulate_scan_detailed(pb.mesh, so);
    char name[32];
    std::snprintf(name, sizeof name, "scan_%03d", i);
    const std::string base(name);
    json e = {{"index", i}, {"motion", mo.name}, {"frame", frame}, {"scan_seed", scan_seed},
              {"shape_coefficients", coeffs_json(s)}, {"scan_vertices", sr.mesh.V.rows()}, {"scan_faces", sr.mesh.F.rows()},
              {"holes_cut", sr.holes_cut}};
    e["scan"] = out.mesh(base, sr.mesh);
    e["registration"] = out.mesh(base + "_registration", pb.mesh);
    std::vector<double> sf(sr.source_face.data(), sr.source_face.data() + sr.source_face.size());
    NpyArray sfa = array_of({sr.source_face.size()}, sf);
    sfa.type = NpyType::Int32;
    e["source_face"] = out.npy(base + "_source_face.npy", sfa);
    e["source_barycentric"] = out.npy(base + "_source_barycentric.npy",
                                      array_of({sr.source_barycentric.rows(), 3}, flat(sr.source_barycentric)));
    e["noise_offset"] = out.npy(base + "_noise_offset.npy",
                                array_of({sr.noise_offset.size()}, std::vector<double>(sr.noise_offset.data(), sr.noise_offset.data() + sr.noise_offset.size())));
    e["rotations"] = out.npy(base + "_rotations.npy", array_of({nJ, 3}, flat(mo.frames[frame].rotations)));
    const auto& t = mo.frames[frame].translation;
    e["root_translation"] = out.npy(base + "_root.npy", array_of({3}, {t.x(), t.y(), t.z()}));
    e["joints"] = out.npy(base + "_joints.npy", array_of({nJ, 3}, flat(pb.joints)));
    scans.push_back(e);
    progress("synth: scan " + std::to_string(i + 1) + "/" + std::to_string(count) + ": " + mo.name + " frame " +
             std::to_string(frame) + ", " + std::to_string(sr.mesh.V.rows()) + " vertices");
  }
  manifest["scans"] = scans;
  return finish(out, manifest, {{"command", "scans"}, {"count", count}});
}

DatasetSummary write_makehuman_export(const std::string& dir, const DatasetOptions& c, const ExportOptions& o) {
  check_dataset_options(c);
  check_export_options(o);
  Output out{dir, c.format};
  const std::string& motions_arg = o.motions;
  const double fps = o.fps;
  const int frames = o.frames;
  if (c.lowres) throw UsageError("export: lowres models cannot be exported (the binding is not linear)");
  const BodySource b = open(c);
  std::vector<Motion> motions;
  for (const auto& m : motion_list(motions_arg, b)) motions.push_back(b.motion(m, fps, frames));
  progress("synth: writing " + b.model.name + " in MakeHuman format with " + std::to_string(motions.size()) + " motions");
  for (const auto& f : save_makehuman_format(b.model, motions, out.dir)) out.files.push_back(f);
  json manifest = {{"command", "export"}, {"fps", fps}};
  manifest.update(body_json(c, b));
  return finish(out, manifest, {{"command", "export"}, {"motions", motions.size()}});
}


}  // namespace baresa::synth
