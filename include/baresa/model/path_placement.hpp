#pragma once
// Where the frames of a latent path lie in the frame of the scans they came from.
//
// A scan end is registered in the model's frame: its scan T is moved onto the template by
// g (RegistrationResult::scan_to_model), the latent body fits g T, and P = g⁻¹ (the end's
// placement, model frame -> scan frame) puts the body back onto T. Two ends of a motion have
// two placements P_a, P_b, and the latent path between their codes carries no rigid motion
// (both bodies were aligned to the template). The frames of the path are placed by the
// similarity motion that continues from P_a through P_b as a one-parameter group:
//
//   P(τ) = E(τ) ∘ S(τ),   E(τ) = (E_b E_a⁻¹)^τ E_a,   S(τ) x = s_a (s_b / s_a)^τ x,
//
// E_i the rigid part (R_i, t_i) and s_i the scale of P_i x = s_i R_i x + t_i. M^τ of a rigid
// motion M = (R, t) is the screw motion with the same axis: rotation by τθ about the axis k of
// R (angle θ ∈ [0, π]) through the point c with (I − R) c = t⊥, and τ t∥ along it; in closed
// form (stable as θ -> 0, where it becomes τ t)
//
//   R^τ = exp(τθ [k]×),   t(τ) = τ t∥ + sin(τθ/2)/sin(θ/2) · Rot_k((τ−1)θ/2) t⊥.
//
// Interpolation over K frames uses τ = k/(K−1) (P(0) = P_a, P(1) = P_b); extrapolation from two
// frames uses τ = k (a constant screw per step: a turning walk keeps turning about the same
// vertical axis, a straight one keeps its line). Ends without a scan (codes, template meshes)
// have the identity placement: their frames stay where the model put them.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <vector>

namespace baresa {

// M^τ of a rigid motion (scale ignored: 1), the screw motion above. τ may be any real number.
SimilarityTransform screw_power(const SimilarityTransform& rigid, double tau);

// P(τ) through placements P_a (τ = 0) and P_b (τ = 1).
SimilarityTransform placement_at(const SimilarityTransform& a, const SimilarityTransform& b, double tau);

// P(k / (K − 1)), k = 0 .. K − 1 (K >= 2; K = 1: P_a).
std::vector<SimilarityTransform> interpolated_placements(const SimilarityTransform& a, const SimilarityTransform& b,
                                                         int K);
// P(k), k = 0 .. K (K + 1 placements; frame 0 at P_a, frame 1 at P_b).
std::vector<SimilarityTransform> extrapolated_placements(const SimilarityTransform& a, const SimilarityTransform& b,
                                                         int K);

// frames[k] moved by placements[k] (equal counts; throws InputError otherwise).
std::vector<Vertices> place_frames(const std::vector<Vertices>& frames,
                                   const std::vector<SimilarityTransform>& placements);

// Whether a placement is the identity (to the last bit).
bool is_identity(const SimilarityTransform& g);

}  // namespace baresa
