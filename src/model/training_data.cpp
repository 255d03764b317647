#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <limits>
#include <numeric>

#include "core/json_input.hpp"

#ifdef BARESA_HAVE_HDF5
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace baresa {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

json read_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / "manifest.json").string();
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open (expected a folder written by baresa synth)");
  const json m = json_input::parse(in, path);
  json_input::require_object(m, path, "manifest.json");
  return m;
}

void check_manifest_vertices(const json& m, const std::string& dir, Eigen::Index nV) {
  const std::string path = (fs::path(dir) / "manifest.json").string();
  const auto v = json_input::optional_integer(m, "vertices", path);
  if (v && *v != nV)
    throw InputError(path + ": meshes of " + std::to_string(*v) + " vertices, the template has " +
                     std::to_string(nV));
}

// The "identities" of the manifest `m` of a `baresa synth COMMAND` folder `dir` whose meshes
// have nV vertices; another folder is an InputError ("not a `baresa synth COMMAND` folder"
// and `why`).
const json& synth_folder_identities(const json& m, const std::string& dir, const std::string& command,
                                    const std::string& why, Eigen::Index nV) {
  const std::string mpath = (fs::path(dir) / "manifest.json").string();
  if (json_input::string_or(m, "command", "", mpath) != command || !m.contains("identities"))
    throw InputError(mpath + ": not a `baresa synth " + command + "` folder" + why);
  check_manifest_vertices(m, dir, nV);
  return json_input::array_field(m, "identities", mpath);
}

// A registered mesh in the template's connectivity.
Vertices read_registered(const std::string& path, const Mesh& tmpl) {
  const Mesh m = read_mesh(path);
  if (m.V.rows() != tmpl.V.rows())
    throw InputError(path + ": " + std::to_string(m.V.rows()) + " vertices, the template has " +
                     std::to_string(tmpl.V.rows()));
  if (m.F.rows() != tmpl.F.rows() || m.F != tmpl.F)
    throw InputError(path + ": connectivity differs from the template's");
  return m.V;
}

void check_which(const std::vector<int>& which, int frames, const std::string& name) {
  for (std::size_t i = 0; i < which.size(); ++i)
    if (which[i] < 0 || which[i] >= frames || (i && which[i] <= which[i - 1]))
      throw InputError(name + ": frame request out of range or unsorted");
}

// Folder sequences: mesh paths per sequence.
class FolderSequences final : public SequenceSet {
 public:
  FolderSequences(const std::vector<std::string>& dirs, const Mesh& tmpl) : tmpl_(tmpl) {
    for (const auto& dir : dirs) {
      const json m = read_manifest(dir);
      const std::string mpath = (fs::path(dir) / "manifest.json").string();
      std::vector<Entry> local = json_input::guarded(mpath, [&] {
        std::vector<Entry> entries;
        for (const auto& id : synth_folder_identities(m, dir, "sequences", " (no identities with sequences)",
                                                      tmpl.V.rows())) {
          json_input::require_object(id, mpath, "an identity");
          const std::string idname = json_input::string_or(id, "name", "id", mpath);
          if (!id.contains("sequences")) throw InputError(mpath + ": identity " + idname + " has no sequences");
          for (const auto& seq : json_input::array_field(id, "sequences", mpath)) {
            json_input::require_object(seq, mpath, "a sequence of " + idname);
            Entry e;
            e.name = idname + "_" + json_input::string_or(seq, "motion", "motion", mpath);
            for (const auto& f : json_input::strings(json_input::array_field(seq, "meshes", mpath), mpath,
                                                     "\"meshes\""))
              e.paths.push_back((fs::path(dir) / f).string());
            entries.push_back(std::move(e));
          }
        }
        return entries;
      });
      std::sort(local.begin(), local.end(), [](const Entry& a, const Entry& b) { return a.name < b.name; });
      for (auto& e : local) entries_.push_back(std::move(e));
      if (!desc_.empty()) desc_ += ", ";
      desc_ += dir;
    }
  }
  int num_sequences() const override { return static_cast<int>(entries_.size()); }
  std::string name(int s) const override { return entries_.at(s).name; }
  int num_frames(int s) const override { return static_cast<int>(entries_.at(s).paths.size()); }
  std::vector<Vertices> frames(int s, const std::vector<int>& which) const override {
    const Entry& e = entries_.at(s);
    check_which(which, num_frames(s), e.name);
    std::vector<Vertices> out;
    for (int f : which) out.push_back(read_registered(e.paths[f], tmpl_));
    return out;
  }
  std::string description() const override { return "sequence folders: " + desc_; }

 private:
  struct Entry {
    std::string name;
    std::vector<std::string> paths;
  };
  Mesh tmpl_;
  std::vector<Entry> entries_;
  std::string desc_;
};

#ifdef BARESA_HAVE_HDF5
// RAII for HDF5 identifiers.
struct H5Id {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5Id(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H5Id() {
    if (id >= 0 && close) close(id);
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  explicit operator bool() const { return id >= 0; }
};

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

std::vector<hsize_t> dataset_dims(hid_t dset) {
  H5Id space(H5Dget_space(dset), H5Sclose);
  const int nd = H5Sget_simple_extent_ndims(space.id);
  std::vector<hsize_t> dims(nd > 0 ? nd : 0);
  if (nd > 0) H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

// A dataset name as messages show it: bytes outside printable ASCII as \xNN (a name is any
// bytes in the file, a newline included, and messages are one line).
std::string shown(const std::string& name) {
  std::string out;
  for (unsigned char c : name) {
    if (c >= 32 && c < 127) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

std::string dims_text(const std::vector<hsize_t>& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + ")";
}

class Hdf5Sequences final : public SequenceSet {
 public:
  Hdf5Sequences(const std::string& path, const Mesh& tmpl) : path_(path), nV_(tmpl.V.rows()) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become our one-line messages
    if (!fs::exists(path)) throw InputError(path + ": no such file");
    // Held by file_ (RAII), so a constructor that throws below still closes the file: a
    // leaked handle kept the file open, and HDF5 then refused to open it again in-process.
    file_.id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file_.id < 0) throw InputError(path + ": not an HDF5 file (or unreadable)");
    std::vector<std::string> names;
    hsize_t idx = 0;
    if (H5Literate(file_.id, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names) < 0)
      throw InputError(path + ": cannot list the file's datasets");
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
      H5Id d(H5Dopen2(file_.id, name.c_str(), H5P_DEFAULT), H5Dclose);
      if (!d) throw InputError(path + ": '" + shown(name) + "' is not a dataset (DFAUST layout: one dataset per sequence)");
      const auto dims = dataset_dims(d.id);
      H5Id type(H5Dget_type(d.id), H5Tclose);
      const H5T_class_t cls = H5Tget_class(type.id);
      if (name == "faces") {
        if (dims.size() != 2 || dims[1] != 3 || static_cast<Eigen::Index>(dims[0]) != tmpl.F.rows())
          throw InputError(path + ": dataset faces has shape " + dims_text(dims) + ", the template has (" +
                           std::to_string(tmpl.F.rows()) + ", 3)");
        if (cls != H5T_INTEGER) throw InputError(path + ": dataset faces is not integer");
        Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> F(tmpl.F.rows(), 3);
        if (H5Dread(d.id, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, F.data()) < 0)
          throw InputError(path + ": cannot read dataset faces");
        if (F != tmpl.F) throw InputError(path + ": dataset faces differs from the template's connectivity");
        continue;
      }
      if (dims.size() != 3 || static_cast<Eigen::Index>(dims[0]) != nV_ || dims[1] != 3 || dims[2] < 1)
        throw InputError(path + ": dataset " + shown(name) + " has shape " + dims_text(dims) + ", expected (" +
                         std::to_string(nV_) + ", 3, frames) to match the template");
      if (cls != H5T_FLOAT) throw InputError(path + ": dataset " + shown(name) + " is not floating point");
      if (dims[2] > static_cast<hsize_t>(std::numeric_limits<int>::max()))
        throw InputError(path + ": dataset " + shown(name) + " claims " + std::to_string(dims[2]) + " frames");
      names_.push_back(name);
      frames_.push_back(static_cast<int>(dims[2]));
    }
    if (names_.empty()) throw InputError(path + ": no sequence datasets");
  }
  int num_sequences() const override { return static_cast<int>(names_.size()); }
  std::string name(int s) const override { return names_.at(s); }
  int num_frames(int s) const override { return frames_.at(s); }
  std::vector<Vertices> frames(int s, const std::vector<int>& which) const override {
    check_which(which, num_frames(s), shown(names_.at(s)));
    H5Id d(H5Dopen2(file_.id, names_[s].c_str(), H5P_DEFAULT), H5Dclose);
    if (!d) throw InputError(path_ + ": cannot open dataset " + shown(names_[s]));
    H5Id fspace(H5Dget_space(d.id), H5Sclose);
    const hsize_t T = static_cast<hsize_t>(frames_[s]);
    std::vector<Vertices> out;
    std::vector<double> buf;
    // Consecutive runs of requested frames are read as one hyperslab (V, 3, run).
    for (std::size_t i = 0; i < which.size();) {
      std::size_t j = i + 1;
      while (j < which.size() && which[j] == which[j - 1] + 1 && j - i < 256) ++j;
      const hsize_t run = j - i;
      const hsize_t start[3] = {0, 0, static_cast<hsize_t>(which[i])};
      const hsize_t count[3] = {static_cast<hsize_t>(nV_), 3, run};
      H5Sselect_hyperslab(fspace.id, H5S_SELECT_SET, start, nullptr, count, nullptr);
      H5Id mspace(H5Screate_simple(3, count, nullptr), H5Sclose);
      buf.resize(static_cast<std::size_t>(nV_) * 3 * run);
      if (H5Dread(d.id, H5T_NATIVE_DOUBLE, mspace.id, fspace.id, H5P_DEFAULT, buf.data()) < 0)
        throw InputError(path_ + ": cannot read dataset " + shown(names_[s]));
      for (hsize_t r = 0; r < run; ++r) {
        Vertices V(nV_, 3);
        for (Eigen::Index v = 0; v < nV_; ++v)
          for (int c = 0; c < 3; ++c) V(v, c) = buf[(static_cast<std::size_t>(v) * 3 + c) * run + r];
        if (!V.allFinite()) throw InputError(path_ + ": dataset " + shown(names_[s]) + " holds non-finite values");
        out.push_back(std::move(V));
      }
      i = j;
    }
    (void)T;
    return out;
  }
  std::string description() const override { return "hdf5: " + path_; }

 private:
  std::string path_;
  Eigen::Index nV_;
  H5Id file_{-1, H5Fclose};
  std::vector<std::string> names_;
  std::vector<int> frames_;
};
#endif

}  // namespace

InMemorySequences::InMemorySequences(std::vector<std::vector<Vertices>> sequences, std::vector<std::string> names)
    : seqs_(std::move(sequences)), names_(std::move(names)) {
  if (names_.empty())
    for (std::size_t s = 0; s < seqs_.size(); ++s) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "seq%04zu", s);
      names_.push_back(buf);
    }
  if (names_.size() != seqs_.size()) throw InputError("in-memory sequences: one name per sequence expected");
}

std::vector<Vertices> InMemorySequences::frames(int s, const std::vector<int>& which) const {
  check_which(which, num_frames(s), name(s));
  std::vector<Vertices> out;
  for (int f : which) out.push_back(seqs_[s][f]);
  return out;
}

std::unique_ptr<SequenceSet> open_sequence_folders(const std::vector<std::string>& dirs, const Mesh& tmpl) {
  if (dirs.empty()) throw InputError("no sequence folders given");
  return std::make_unique<FolderSequences>(dirs, tmpl);
}

Mesh read_sequence_folder_template(const std::string& dir) {
  const json m = read_manifest(dir);
  const std::string mpath = (fs::path(dir) / "manifest.json").string();
  if (!m.contains("template")) throw InputError(mpath + ": no \"template\" entry");
  return read_mesh((fs::path(dir) / json_input::string_field(m, "template", mpath)).string());
}

std::vector<Vertices> read_identity_folder(const std::string& dir, const Mesh& tmpl) {
  const json m = read_manifest(dir);
  const std::string mpath = (fs::path(dir) / "manifest.json").string();
  std::vector<Vertices> out;
  for (const auto& id : synth_folder_identities(m, dir, "identities", "", tmpl.V.rows())) {
    json_input::require_object(id, mpath, "an identity");
    out.push_back(read_registered((fs::path(dir) / json_input::string_field(id, "mesh", mpath)).string(), tmpl));
  }
  if (out.empty()) throw InputError(mpath + ": no identities");
  return out;
}

bool have_hdf5() {
#ifdef BARESA_HAVE_HDF5
  return true;
#else
  return false;
#endif
}

std::unique_ptr<SequenceSet> open_dfaust_hdf5(const std::string& path, const Mesh& tmpl) {
#ifdef BARESA_HAVE_HDF5
  // The HDF5 library (Debian's 1.10) can crash on a malformed file while reading its structure
  // (fuzz_hdf5: a NULL dereference inside H5Literate on a damaged local heap). The structure is
  // therefore read first in a child process: if that dies of a signal, the file is reported
  // instead of crashing this process. The child only reads and exits (_exit, no destructors).
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child == 0) {
    // Die plainly on a fault (no inherited crash handlers of the host program run here).
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
    int code = 0;
    try {
      Hdf5Sequences probe(path, tmpl);
    } catch (...) {
      code = 2;  // an ordinary input error: the parent reports it below
    }
    ::_exit(code);
  }
  if (child > 0) {
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    // 0: the structure reads; 2: an input error, reported below by reading it here; anything
    // else (a signal, or an exit by a crash handler) is a crash of the library.
    const bool crashed = WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0 &&
                                                 WEXITSTATUS(status) != 2);
    if (crashed)
      throw InputError(path + ": malformed HDF5 file (the HDF5 library crashed reading its structure)");
  }  // fork failed: read it here
  return std::make_unique<Hdf5Sequences>(path, tmpl);
#else
  (void)tmpl;
  throw InputError(path + ": this build of baresa has no HDF5 support (install libhdf5-dev and rebuild)");
#endif
}

BodySequences::BodySequences(const synth::BodySource& body, std::vector<Eigen::VectorXd> shapes,
                             const std::vector<std::string>& motions, double fps, int frames)
    : body_(body), shapes_(std::move(shapes)) {
  for (const auto& m : motions) motions_.push_back(body.motion(m, fps, frames));
  index_entries();
}

BodySequences::BodySequences(const synth::BodySource& body, std::vector<Eigen::VectorXd> shapes,
                             std::vector<synth::Motion> motions)
    : body_(body), shapes_(std::move(shapes)), motions_(std::move(motions)) {
  for (const auto& m : motions_)
    for (const auto& p : m.frames)
      if (p.rotations.rows() != body.model.num_joints())
        throw InputError("motion " + m.name + ": " + std::to_string(p.rotations.rows()) + " joints, the body has " +
                         std::to_string(body.model.num_joints()));
  index_entries();
}

void BodySequences::index_entries() {
  for (std::size_t i = 0; i < shapes_.size(); ++i)
    for (std::size_t k = 0; k < motions_.size(); ++k) {
      char id[32];
      std::snprintf(id, sizeof id, "id%03zu", i);
      entries_.push_back({std::string(id) + "_" + motions_[k].name, static_cast<int>(i), static_cast<int>(k)});
    }
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.name < b.name; });
}

int BodySequences::num_frames(int s) const { return motions_.at(entries_.at(s).motion).num_frames(); }

std::vector<Vertices> BodySequences::frames(int s, const std::vector<int>& which) const {
  const Entry& e = entries_.at(s);
  check_which(which, num_frames(s), e.name);
  std::vector<Vertices> out(which.size());
  const auto& mo = motions_[e.motion];
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(which.size()); ++i)
    out[i] = synth::pose_body(body_.model, shapes_[e.identity], mo.frames[which[i]]).mesh.V;
  return out;
}

std::string BodySequences::description() const {
  std::string m;
  for (const auto& mo : motions_) m += (m.empty() ? "" : ",") + mo.name;
  return "body " + body_.spec + " (" + body_.model.name + "), " + std::to_string(shapes_.size()) +
         " identities, motions " + m;
}

std::vector<Vertices> body_identities(const synth::BodySource& body, const std::vector<Eigen::VectorXd>& shapes) {
  std::vector<Vertices> out;
  const synth::Pose rest = synth::rest_pose(body.model.num_joints());
  for (const auto& c : shapes) out.push_back(synth::pose_body(body.model, c, rest).mesh.V);
  return out;
}

std::vector<Eigen::VectorXd> draw_shapes(const synth::BodySource& body, int count, std::uint64_t seed) {
  DeterministicRandom rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < count; ++i) out.push_back(synth::sample_shape(rng, body.model.num_shapes()));
  return out;
}

}  // namespace baresa
