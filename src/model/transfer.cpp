#include <baresa/core/error.hpp>
#include <baresa/model/transfer.hpp>
#include <string>

namespace baresa {

PathCodes transfer_motion(const LatentModel& model, const PathCodes& motion, const Eigen::VectorXd& target_code) {
  if (target_code.size() != model.code_size())
    throw InputError("transfer: target code has " + std::to_string(target_code.size()) + " entries, model needs " +
                     std::to_string(model.code_size()));
  if (!target_code.allFinite()) throw InputError("transfer: target code has a non-finite entry");
  const Eigen::VectorXd shape = model.shape_part(target_code);
  PathCodes out;
  out.reserve(motion.size());
  for (std::size_t t = 0; t < motion.size(); ++t) {
    if (motion[t].size() != model.code_size())
      throw InputError("transfer: motion code " + std::to_string(t) + " has " + std::to_string(motion[t].size()) +
                       " entries, model needs " + std::to_string(model.code_size()));
    if (!motion[t].allFinite())
      throw InputError("transfer: motion code " + std::to_string(t) + " has a non-finite entry");
    out.push_back(model.with_shape(motion[t], shape));
  }
  return out;
}

}  // namespace baresa
