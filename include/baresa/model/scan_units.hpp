#pragma once
// Whether a scan is in the model's units. Models are in metres; a scan in millimetres (or
// centimetres, inches) is about 1000 (100, 39) times the template's size, and fitting it
// without a scale gives nonsense that looks like a result (a data term that never moves,
// frames kilometres tall). The size of a mesh is the diagonal of its bounding box; a scan
// of a body, whole or partial, is within a factor of a few of the template.
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <string>

namespace baresa {

// diagonal(scan) / diagonal(template).
double scan_scale_ratio(const Mesh& scan, const LatentModel& model);

// The bounds outside which a scan is taken to be in other units than the model.
constexpr double kScanScaleMin = 0.2, kScanScaleMax = 5.0;

// Throws InputError "NAME: ... ≈ 1000× the model's size ...: millimetres? ..." when the ratio
// is outside [kScanScaleMin, kScanScaleMax], unless the alignment is Similarity (which fits
// the scale). The one check of every command and binding that fits a model to a scan.
void check_scan_units(const Mesh& scan, const LatentModel& model, PreAlignment alignment, const std::string& name);

}  // namespace baresa
