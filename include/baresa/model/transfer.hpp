#pragma once
// Motion transfer (docs/theory.md §5.6): every code of a motion keeps its pose part and takes the
// target's shape part, α'_t = [pose(α_t); shape(α_target)], decoded with the model.
#include <baresa/match/path_problem.hpp>
#include <baresa/model/latent_model.hpp>

namespace baresa {

// Throws InputError for codes of the wrong size.
PathCodes transfer_motion(const LatentModel& model, const PathCodes& motion,
                          const Eigen::VectorXd& target_code);

}  // namespace baresa
