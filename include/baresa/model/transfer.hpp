#pragma once
// Motion transfer in the latent space: the motion α_0 … α_{T−1} of body A is carried onto body
// B (code β, e.g. retrieved from a scan of B) by its code displacements,
//
//   α'_t = β + (α_t − α_0),
//
// the translation of the motion's latent tangent vectors from A's first frame to B: the
// latent metric is the identity at the template (G-orthonormal bases), so translation is the
// transport of the flat metric there. Swapping shape codes instead ([pose(α_t); shape(β)])
// keeps A's body in the pose part, because pose codes carry shape: on MakeHuman a third of the
// identity variance lies in the pose span (measured in bench/transfer_bench: swapping gives
// 42–61 mm against B's true motion, displacements 6–14 mm). The frame B is given in plays the
// part of A's first frame.
#include <baresa/match/path_problem.hpp>
#include <baresa/model/latent_model.hpp>

namespace baresa {

// Throws InputError for codes of the wrong size, non-finite codes or an empty motion.
PathCodes transfer_motion(const LatentModel& model, const PathCodes& motion,
                          const Eigen::VectorXd& target_code);

}  // namespace baresa
