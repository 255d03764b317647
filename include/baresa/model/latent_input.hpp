#pragma once
// What an input of the latent commands (extrapolate, interpolate, transfer) is, and its code:
//   * a code: a .npy file or a `register` output folder (code.npy), used as it is;
//   * a mesh in the model's template connectivity (same vertex count and faces): encoded
//     exactly by least squares, α = (BᵀB)⁻¹ Bᵀ (q − q̄) (no scale is fitted: it must be in
//     the model's units);
//   * any other mesh, a scan: read and checked now (faces, units unless the alignment fits a
//     scale), its code retrieved later by register_scan; optionally a registration folder
//     <dir>/<stem>/ with code.npy and result.json beside the scan is reused instead.
// Everything is read and checked when the input is classified, before any long work.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <optional>
#include <string>

namespace baresa {

enum class LatentInputKind { Code, EncodedMesh, Scan, ReusedRegistration };

struct LatentInput {
  std::string path;
  LatentInputKind kind = LatentInputKind::Code;
  Eigen::VectorXd code;      // set unless kind == Scan (until the scan is registered)
  std::optional<Mesh> scan;  // kind == Scan: the checked scan to register
  std::string reused;        // kind == ReusedRegistration: the folder whose code.npy was read
  // The alignment of the input's frame onto the model's (RegistrationResult::scan_to_model):
  // a reused registration's from its result.json, a scan's once registered; the identity for
  // codes and template meshes (already in the model's frame). Its inverse places frames back
  // on the input (path_placement.hpp).
  SimilarityTransform scan_to_model;
};

// A Scan input registered: its code and alignment (kind stays Scan, scan is kept).
void set_registration(LatentInput& input, const RegistrationResult& registration);

// Reads a scan: a mesh with faces, finite, in the model's units unless the alignment fits a
// scale (check_scan_units). Throws InputError naming the file.
Mesh read_scan(const std::string& path, const LatentModel& model, PreAlignment alignment);

// Whether a mesh has the model's template connectivity (vertex count and faces).
bool has_template_connectivity(const Mesh& mesh, const LatentModel& model);

// Classifies and reads `path` (see above). Throws InputError naming the file.
LatentInput read_latent_input(const std::string& path, const LatentModel& model, PreAlignment alignment,
                              bool reuse_registrations = false);

// The words result files and summaries use: "code", "registered mesh (encoded)",
// "scan (registered)", "scan (reused registration DIR)"; with fixed (an end that does not
// move in interpolation) "code (fixed)" and "registered mesh (encoded, fixed)".
std::string input_kind_label(const LatentInput& input, bool fixed = false);

}  // namespace baresa
