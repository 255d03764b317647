// baresa synth sequences | identities | scans: synthetic bodies with known ground truth.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"
#include "cli/output_folder.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using synth::BodySource;

constexpr int max_count = 100000;  // identities, scans

struct Output {
  std::string dir;     // the staging folder of `folder`
  std::string format;  // "ply" | "obj"
  OutputFolder* folder = nullptr;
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

struct Common {
  CommonOptions common;
  std::string body;
  bool lowres = false;
  int resolution = 2500;
  std::uint64_t seed = 0;
  std::string out;
  bool overwrite = false;
  std::string format;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

Common parse_common(Args& args) {
  Common c;
  c.common = common_options(args);
  c.body = args.option("--body", "mannequin");
  c.lowres = args.flag("--lowres");
  if (args.given("--resolution") && c.body != "mannequin")
    throw UsageError("--resolution applies to --body mannequin only (a --body DIR has its own mesh)");
  c.resolution = static_cast<int>(args.integer_in("--resolution", 2500, 500, 100000));
  c.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", 0));
  c.out = args.required("--out");
  c.overwrite = args.flag("--overwrite");
  c.format = args.option("--format", "ply");
  if (c.format != "ply" && c.format != "obj") throw UsageError("--format must be ply or obj, got '" + c.format + "'");
  return c;
}

BodySource open(const Common& c) {
  progress("synth: opening body " + c.body + (c.body == "mannequin" ? " (" + std::to_string(c.resolution) + " vertices)" : ""));
  BodySource b = synth::open_body(c.body, c.lowres, c.resolution);
  progress("synth: " + b.model.name + ": " + std::to_string(b.model.output_faces().maxCoeff() + 1) + " output vertices, " +
           std::to_string(b.model.num_joints()) + " joints, " + std::to_string(b.model.num_shapes()) + " shape parameters");
  return b;
}

json body_json(const Common& c, const BodySource& b) {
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

// Writes the manifest (listing itself last), puts the folder in place and prints the summary.
int finish(const Common& c, Output& out, json manifest, json summary) {
  out.files.push_back("manifest.json");
  manifest["files"] = out.files;
  write_file_atomically((fs::path(out.dir) / "manifest.json").string(), manifest.dump(1) + "\n");
  out.folder->commit();
  summary["out"] = c.out;
  summary["manifest"] = (fs::path(c.out) / "manifest.json").string();
  summary["files"] = out.files.size();
  add_host_compute_fields(summary, std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count());
  if (c.common.json) std::cout << summary.dump(2) << "\n";
  else std::printf("wrote %zu files to %s (manifest.json lists them)\n", out.files.size(), c.out.c_str());
  return 0;
}

// --count K (the one name for counts); --identities K, its old name, still works with a warning.
int count_option(Args& args) {
  args.exclusive({"--count", "--identities"});
  if (args.given("--identities")) {
    std::fprintf(stderr, "baresa synth: warning: --identities is now --count\n");
    return static_cast<int>(args.integer_in("--identities", 1, 1, max_count));
  }
  return static_cast<int>(args.integer_in("--count", 1, 1, max_count));
}

int run_sequences(Args& args, const Common& c, Output& out) {
  const int identities = count_option(args);
  // With --random-motions and no --motions, only the random motions are written.
  const int random_motions = static_cast<int>(args.integer_in("--random-motions", 0, 0, 100000));
  const std::string motions_arg = args.option("--motions", random_motions > 0 ? "none" : "all");
  const double fps = args.number_positive("--fps", 60.0);
  const int frames = static_cast<int>(args.integer_in("--frames", 0, 1, 1000000));  // 0: full length
  args.finish();
  if (random_motions > 0 && c.body == "mannequin")
    throw UsageError("--random-motions needs a MakeHuman-format --body DIR (the pose sampler works on its cmu_mb rig)");
  if (motions_arg == "none" && random_motions == 0) throw UsageError("--motions none needs --random-motions N");
  const BodySource b = open(c);
  const auto motions = motions_arg == "none" ? std::vector<std::string>{} : motion_list(motions_arg, b);
  for (const auto& m : motions) b.motion(m, fps, 1);  // validate names before writing anything
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(b.model.num_shapes());
  json manifest = {{"command", "sequences"}, {"seed", c.seed}, {"fps", fps}, {"format", c.format}};
  manifest.update(body_json(c, b));
  manifest["template"] = out.mesh("template", b.model.output_mesh(b.model.rest.V));
  synth::JointArray J0 = b.model.shaped_joints(zero);
  manifest["template_joints"] = out.npy("template_joints.npy", array_of({J0.rows(), 3}, flat(J0)));

  DeterministicRandom rng(c.seed);
  std::vector<Eigen::VectorXd> shapes;
  for (int i = 0; i < identities; ++i) shapes.push_back(synth::sample_shape(rng, b.model.num_shapes()));
  std::vector<double> all;
  for (const auto& s : shapes) all.insert(all.end(), s.data(), s.data() + s.size());
  manifest["shapes"] = out.npy("shapes.npy", array_of({identities, b.model.num_shapes()}, all));

  std::vector<synth::Motion> loaded;
  for (const auto& m : motions) loaded.push_back(b.motion(m, fps, frames));
  json random_names = json::array();
  if (random_motions > 0) {
    progress("synth: drawing " + std::to_string(random_motions) + " random motions (seed " + std::to_string(c.seed) + ")");
    const synth::PoseSampler sampler = synth::PoseSampler::open(b.spec);
    for (auto& m : sampler.motions(c.seed, random_motions, fps)) {
      random_names.push_back(m.name);
      loaded.push_back(frames > 0 ? synth::resample(m, fps, frames) : std::move(m));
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
        const synth::PosedBody pb = synth::pose_body(b.model, shapes[i], mo.frames[f]);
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
  return finish(c, out, manifest, {{"command", "sequences"}, {"count", identities}, {"motions", motions},
                                   {"random_motions", random_names}, {"meshes", meshes}});
}

// "NAME" or "NAME:FRAME"; "rest" = all rotations zero.
synth::Pose named_pose(const BodySource& b, const std::string& spec, std::string& motion, int& frame) {
  motion = spec, frame = 0;
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    motion = spec.substr(0, colon);
    frame = static_cast<int>(parse_integer(spec.substr(colon + 1), "--pose frame"));
  }
  if (motion == "rest") return synth::rest_pose(b.model.num_joints());
  const synth::Motion mo = b.motion(motion, 60.0);
  if (frame < 0 || frame >= mo.num_frames())
    throw UsageError("--pose " + spec + ": frame out of range (the motion has " + std::to_string(mo.num_frames()) + " frames)");
  return mo.frames[frame];
}

int run_identities(Args& args, const Common& c, Output& out) {
  const int count = static_cast<int>(args.integer_in("--count", 1, 1, max_count));
  const std::string pose_spec = args.option("--pose", "rest");
  args.finish();
  const BodySource b = open(c);
  std::string motion;
  int frame = 0;
  const synth::Pose pose = named_pose(b, pose_spec, motion, frame);
  json manifest = {{"command", "identities"}, {"seed", c.seed}, {"format", c.format}, {"pose", {{"motion", motion}, {"frame", frame}}}};
  manifest.update(body_json(c, b));
  const int nJ = b.model.num_joints();
  manifest["pose"]["rotations"] = out.npy("pose_rotations.npy", array_of({nJ, 3}, flat(pose.rotations)));
  manifest["pose"]["root_translation"] = out.npy("pose_root.npy", array_of({3}, {pose.translation.x(), pose.translation.y(), pose.translation.z()}));
  DeterministicRandom rng(c.seed);
  std::vector<double> all, joints;
  json ids = json::array();
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd s = synth::sample_shape(rng, b.model.num_shapes());
    const synth::PosedBody pb = synth::pose_body(b.model, s, pose);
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
  return finish(c, out, manifest, {{"command", "identities"}, {"count", count}});
}

// A scan on one of a MakeHuman-format model's bound topologies (alt/NAME, template_low)
// instead of iso-surface re-meshing: the binding applied to the posed template gives the
// scan's vertices (exact correspondences: the binding's face and barycentrics), then the
// scan simulator's steps after meshing (scan_meshed_surface): partial view, holes, clean-up,
// noise along normals.
// The bound topologies of a MakeHuman-format body folder: every "<prefix>.obj" beside a
// "<prefix>_binding_faces.npy", in the folder and in alt/, as "<prefix>" ("alt/male_generic").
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

ScanResult topology_scan(const Mesh& posed_template, const synth::SurfaceBinding& binding, const ScanOptions& so) {
  const Mesh surface{binding.apply(posed_template.V, posed_template.F), binding.output_faces};
  return scan_meshed_surface(surface, binding.faces, binding.bary, so);
}

int run_scans(Args& args, const Common& c, Output& out) {
  const int count = static_cast<int>(args.integer_in("--count", 1, 1, max_count));
  const double noise_mm = args.number_nonnegative("--noise", 0.0);
  const int holes = static_cast<int>(args.integer_in("--holes", 0, 0, max_scan_holes));
  const bool partial = args.flag("--partial");
  const double voxel = args.number_positive("--voxel", 0.01);
  const double hole_radius = args.number_positive("--hole-radius", 0.05);
  const int cameras = static_cast<int>(args.integer_in("--cameras", 4, 1, 64));
  const std::string motions_arg = args.option("--motions", "all");
  const std::string topology = args.option("--topology", "");
  args.finish();
  args.needs("--cameras", "--partial");
  args.needs("--hole-radius", "--holes");
  const BodySource b = open(c);
  std::optional<synth::SurfaceBinding> binding;
  if (!topology.empty()) {
    if (b.mannequin || c.lowres)
      throw UsageError("--topology needs a full-resolution MakeHuman-format --body DIR (no --lowres)");
    const std::vector<std::string> known = bound_topologies(b.spec);
    if (std::find(known.begin(), known.end(), topology) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw UsageError("--topology: no bound topology '" + topology + "' in " + b.spec + " (" +
                       (list.empty() ? std::string("it has none") : "expected one of " + list) + ")");
    }
    binding = synth::load_makehuman_binding(b.spec, topology, b.model.rest.F.rows());
  }
  const auto motions = motion_list(motions_arg, b);
  std::vector<synth::Motion> loaded;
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
    const Eigen::VectorXd s = synth::sample_shape(rng, b.model.num_shapes());
    const synth::Motion& mo = loaded[rng.below(loaded.size())];
    const int frame = static_cast<int>(rng.below(static_cast<std::uint64_t>(mo.num_frames())));
    const std::uint64_t scan_seed = c.seed * 1000003ULL + static_cast<std::uint64_t>(i) + 1;
    const synth::PosedBody pb = synth::pose_body(b.model, s, mo.frames[frame]);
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
  return finish(c, out, manifest, {{"command", "scans"}, {"count", count}});
}

int run_export(Args& args, const Common& c, Output& out) {
  const std::string motions_arg = args.option("--motions", "all");
  const double fps = args.number_positive("--fps", 60.0);
  const int frames = static_cast<int>(args.integer_in("--frames", 0, 1, 1000000));  // 0: full length
  args.finish();
  if (c.lowres) throw UsageError("export: --lowres models cannot be exported (the binding is not linear)");
  const BodySource b = open(c);
  std::vector<synth::Motion> motions;
  for (const auto& m : motion_list(motions_arg, b)) motions.push_back(b.motion(m, fps, frames));
  progress("synth: writing " + b.model.name + " in MakeHuman format with " + std::to_string(motions.size()) + " motions");
  for (const auto& f : synth::save_makehuman_format(b.model, motions, out.dir)) out.files.push_back(f);
  json manifest = {{"command", "export"}, {"fps", fps}};
  manifest.update(body_json(c, b));
  return finish(c, out, manifest, {{"command", "export"}, {"motions", motions.size()}});
}

int run_synth(Args& args) {
  // The verb comes first: baresa synth VERB ...
  const std::string verb = args.verb({"sequences", "identities", "scans", "export"});
  if (verb.empty()) throw UsageError("synth: expected sequences, identities, scans or export first (see --help)");
  const Common c = parse_common(args);
  // Written into a staging folder beside --out, put in its place when complete: a non-empty
  // --out is refused unless --overwrite (no stale scans beside a new manifest), and a run that
  // fails leaves nothing.
  OutputFolder folder(c.out, c.overwrite);
  Output out{folder.staging(), c.format, &folder};
  if (verb == "sequences") return run_sequences(args, c, out);
  if (verb == "identities") return run_identities(args, c, out);
  if (verb == "export") return run_export(args, c, out);
  return run_scans(args, c, out);
}

const CommandRegistration reg(
    {"synth", "synthetic bodies with ground truth: motion sequences, identities, scans",
     "usage: baresa synth sequences  [BODY] --count K [--motions train|test|all|none|a,b,...] [--random-motions N]\n"
     "                               [--fps F] [--frames N] --out DIR\n"
     "       baresa synth identities [BODY] --count K [--pose NAME[:FRAME]|rest] --out DIR\n"
     "       baresa synth scans      [BODY] --count K [--motions train|test|all|a,b,...] [--noise MM] [--holes H] [--partial]\n"
     "                               [--topology NAME] --out DIR\n"
     "       baresa synth export     [BODY] [--motions a,b,...|all] [--fps F] [--frames N] --out DIR\n"
     "BODY:  --body mannequin|DIR [--resolution R] [--lowres]\n"
     "common: [--seed S] [--format ply|obj] [--overwrite] [--quiet] [--json]\n\n"
     "--body mannequin (default) is the built-in procedural body (--resolution R vertices,\n"
     "500..100000, default 2500; 12 shape parameters, 19 joints, motions jumping_jacks punching knees\n"
     "running_on_spot shake_arms chicken_wings one_leg_jump hips). --body DIR reads a\n"
     "MakeHuman-format directory such as ../shared/data/makehuman (16 shape modes, 31 joints,\n"
     "its shipped motions); --lowres produces meshes on template_low's connectivity.\n\n"
     "Identities draw shape coefficients c_k ~ N(0, 1) clamped to [-2.5, 2.5] from\n"
     "std::mt19937_64(seed) with a Box-Muller transform: a seed reproduces every file bit for bit.\n\n"
     "sequences: K (--count, default 1) identities each perform every motion (at --fps,\n"
     "  default 60; --frames N >= 1 caps or sets the length, default the motion's); writes idNNN/MOTION/frame_FFFF.ply and rotations.npy (frames, J, 3\n"
     "  axis-angle), root.npy (frames, 3), joints.npy (posed joints), template.ply, shapes.npy.\n"
     "  --random-motions N (MakeHuman bodies) adds N random smooth motions random_s<seed>_<i>\n"
     "  through poses within the joint limits of design/JOINT_LIMITS.md, self-intersecting poses\n"
     "  rejected (docs/synth.md); without --motions they are the only ones (--motions none).\n"
     "identities: K identities in one pose (a motion frame NAME:FRAME, or rest = the A-pose).\n"
     "scans: K shaped bodies in random frames of --motions (default all), each re-meshed by the\n"
     "  scan simulator (--voxel M, default 0.01), with Gaussian noise along normals (--noise MM),\n"
     "  H holes (--holes 0..1000, --hole-radius M) and optionally only what --cameras C\n"
     "  (1..64, default 4) see (--partial); stored with its ground-truth registration (template connectivity) and the\n"
     "  source face and barycentrics of every scan vertex on it. --topology NAME (MakeHuman\n"
     "  bodies: alt/male_generic, alt/female_generic, ..., template_low) takes that bound\n"
     "  topology of the posed body instead of re-meshing (exact correspondences).\n\n"
     "export: writes the body model and its motions in the MakeHuman format (template.obj,\n"
     "  shape_basis.npy, joints_rest.npy, joint_shape_basis.npy, weights.npy, skeleton.json,\n"
     "  shape_names.json, motions/; float64 arrays) so --body DIR and other tools can read it.\n\n"
     "--motions: all (default), a comma-separated list, or the body's split: train | test\n"
     "  (MakeHuman: motions/index.json \"splits\"; mannequin: train = jumping_jacks punching knees\n"
     "  running_on_spot hips, test = shake_arms chicken_wings one_leg_jump).\n\n"
     "manifest.json lists every file written, the shape coefficients and the motions.\n"
     "Output is written atomically: into a folder beside DIR, put in its place when complete; a\n"
     "non-empty DIR is refused unless --overwrite (which replaces its contents), and a failed run\n"
     "leaves nothing. --json prints a summary on stdout (command, out,\n"
     "manifest, files, count or motions, meshes for sequences, seconds, device, precision,\n"
     "backend); progress goes to stderr. --resolution needs --body mannequin.\n",
     run_synth});

}  // namespace
}  // namespace baresa::cli
