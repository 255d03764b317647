#include <baresa/model/transfer_inputs.hpp>

#include <baresa/core/error.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/registration_folder.hpp>
#include <algorithm>
#include <filesystem>

namespace baresa {

namespace fs = std::filesystem;

namespace {

// Sub-folders of dir holding a code.npy and a result.json (a `register` batch output), sorted.
std::vector<fs::path> registration_folders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "code.npy") && fs::exists(e.path() / "result.json"))
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

MotionInput read_motion_input(const std::string& path, const LatentModel& model, PreAlignment alignment) {
  MotionInput m;
  if (fs::is_directory(path)) {
    const auto regs = registration_folders(path);
    if (!regs.empty()) {
      for (const auto& r : regs) m.frames.push_back(read_latent_input(r.string(), model, alignment));
      m.kind = "registrations";
    } else {
      const std::vector<batch::Item> items = collect_scans({path});
      if (items.empty()) throw InputError(path + ": no frames (.obj/.ply or registrations)");
      for (const auto& item : items) m.frames.push_back(read_latent_input(item.input, model, alignment));
      m.kind = "meshes";
    }
  } else {
    for (Eigen::VectorXd& c : read_codes(path, model)) {
      LatentInput in;
      in.path = path;
      in.code = std::move(c);
      m.frames.push_back(std::move(in));
    }
    m.kind = "codes";
  }
  return m;
}

TransferCodes transfer_codes(const LatentModel& model, MotionInput& motion, LatentInput& target,
                             const std::string& target_path, RegistrationOptions ro, const std::string& dir,
                             const std::string& model_path, bool png) {
  TransferCodes t;
  const fs::path d(dir);
  auto ctx = [&]() -> const LatentContext& {
    if (!t.context) t.context = make_latent_context(model, ro.h2_compute);
    return *t.context;
  };
  if (target.scan) {
    const fs::path tdir = d / "target";
    ro.label = "register target";
    const RegistrationResult r = register_scan(model, *target.scan, ro, &ctx());
    fs::create_directories(tdir);
    write_registration_folder(tdir.string(), model, r, ro, ctx(), *target.scan, target_path, model_path, png);
    target.code = r.code;
  }
  for (LatentInput& f : motion.frames) {
    if (f.scan) {
      const std::string name = fs::path(f.path).stem().string();
      const fs::path fdir = d / "motion" / name;
      ro.label = "register " + name;
      const RegistrationResult r = register_scan(model, *f.scan, ro, &ctx());
      fs::create_directories(fdir);
      write_registration_folder(fdir.string(), model, r, ro, ctx(), *f.scan, f.path, model_path, png);
      f.code = r.code;
      ++t.registered;
    } else if (f.kind == LatentInputKind::EncodedMesh) {
      ++t.encoded;
    }
    t.motion.push_back(f.code);
  }
  t.target = target.code;
  return t;
}

}  // namespace baresa
