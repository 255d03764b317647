#pragma once
// Checks a mesh must pass before a computation that would otherwise return nonsense:
// faces on which the H2 metric is undefined, and coordinates an fp32 kernel cannot hold.
// (validate() in mesh.hpp is the structural check every reader applies.)
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <string>

namespace baresa {

// Faces on which the H2 metric is undefined (its face metric g = [e1 e2]ᵀ[e1 e2] is singular
// and the unit normal does not exist): a vertex index used twice, or an area
// |e1 x e2| / 2 <= degenerate_area_ratio() * (bounding-box diagonal)² (the same threshold as
// MeshReport::zero_area_faces; below it det g carries no significant digit in fp64).
// Throws InputError("<name>: face F ... (N degenerate faces ...)") naming the first such face
// (after validate()). Solvers call it on the meshes whose metric they evaluate, before their
// first iteration.
void validate_nondegenerate(const Mesh& mesh, const std::string& name);
double degenerate_area_ratio();  // 1e-12

// Largest |coordinate| and smallest non-zero bounding-box diagonal (metres) that an fp32
// computation represents: products of two face areas (~|x|⁴) stay below FLT_MAX (3.4e38, so
// |x| <= 1e9) and above FLT_MIN (1.2e-38, so a diagonal >= 1e-9).
constexpr double kFloat32MaxCoordinate = 1e9;
constexpr double kFloat32MinDiagonal = 1e-9;

// Throws InputError("<name>: vertex I has a coordinate of magnitude X m, beyond ...; use
// PRECISION_OPTION fp64") when `precision` is Float32 and V leaves the range above (the
// caller's name of its precision setting, "--precision" on the CLI; "": no such hint);
// Float64 accepts every finite coordinate.
void validate_precision(const Vertices& V, Precision precision, const std::string& name,
                        const std::string& precision_option = "precision");

}  // namespace baresa
