#include <baresa/core/error.hpp>
#include <baresa/model/transfer.hpp>
#include <string>

namespace baresa {

PathCodes transfer_motion(const LatentModel& model, const PathCodes& motion, const Eigen::VectorXd& target_code) {
  if (target_code.size() != model.code_size())
    throw InputError("transfer: target code has " + std::to_string(target_code.size()) + " entries, model needs " +
                     std::to_string(model.code_size()));
  if (!target_code.allFinite()) throw InputError("transfer: target code has a non-finite entry");
  if (motion.empty()) throw InputError("transfer: the motion has no frames");
  PathCodes out;
  out.reserve(motion.size());
  for (std::size_t t = 0; t < motion.size(); ++t) {
    if (motion[t].size() != model.code_size())
      throw InputError("transfer: motion code " + std::to_string(t) + " has " + std::to_string(motion[t].size()) +
                       " entries, model needs " + std::to_string(model.code_size()));
    if (!motion[t].allFinite())
      throw InputError("transfer: motion code " + std::to_string(t) + " has a non-finite entry");
    out.push_back(target_code + (motion[t] - motion.front()));  // β + (α_t − α_0)
  }
  return out;
}

}  // namespace baresa
