#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace baresa {

namespace fs = std::filesystem;

Mesh read_scan(const std::string& path, const LatentModel& model, PreAlignment alignment) {
  const Mesh scan = read_mesh(path);
  validate(scan, path);
  if (scan.F.rows() == 0) throw InputError(path + ": no faces (a scan needs faces)");
  check_scan_units(scan, model, alignment, path);
  return scan;
}

bool has_template_connectivity(const Mesh& mesh, const LatentModel& model) {
  return mesh.V.rows() == model.num_vertices() && mesh.F.rows() == model.faces().rows() && mesh.F == model.faces();
}

LatentInput read_latent_input(const std::string& path, const LatentModel& model, PreAlignment alignment,
                              bool reuse_registrations) {
  LatentInput in;
  in.path = path;
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  if (is_code_path(path)) {
    in.code = code_from_path(path, model);
    in.kind = LatentInputKind::Code;
    return in;
  }
  Mesh m = read_mesh(path);
  validate(m, path);
  if (has_template_connectivity(m, model)) {
    check_scan_units(m, model, PreAlignment::None, path);  // encoded as it is: no scale is fitted
    in.code = model.encode(m.V);
    in.kind = LatentInputKind::EncodedMesh;
    return in;
  }
  if (m.F.rows() == 0) throw InputError(path + ": no faces (a scan needs faces)");
  const fs::path reuse = fs::path(path).parent_path() / fs::path(path).stem();
  if (reuse_registrations && fs::exists(reuse / "code.npy") && fs::exists(reuse / "result.json")) {
    in.code = read_code((reuse / "code.npy").string(), model);
    in.kind = LatentInputKind::ReusedRegistration;
    in.reused = reuse.string();
    std::ifstream f(reuse / "result.json");
    std::stringstream text;
    text << f.rdbuf();
    if (!f) throw InputError((reuse / "result.json").string() + ": cannot read");
    in.scan_to_model = alignment_from_report(text.str(), (reuse / "result.json").string());
    return in;
  }
  check_scan_units(m, model, alignment, path);
  in.scan = std::move(m);
  in.kind = LatentInputKind::Scan;
  return in;
}

void set_registration(LatentInput& input, const RegistrationResult& r) {
  input.code = r.code;
  input.scan_to_model = r.scan_to_model;
}

std::string input_kind_label(const LatentInput& input, bool fixed) {
  switch (input.kind) {
    case LatentInputKind::Code: return fixed ? "code (fixed)" : "code";
    case LatentInputKind::EncodedMesh: return fixed ? "registered mesh (encoded, fixed)" : "registered mesh (encoded)";
    case LatentInputKind::ReusedRegistration: return "scan (reused registration " + input.reused + ")";
    case LatentInputKind::Scan: break;
  }
  return "scan (registered)";
}

}  // namespace baresa
