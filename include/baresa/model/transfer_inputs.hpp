#pragma once
// The inputs of a motion transfer (model/transfer.hpp) read and turned into codes:
//  * the motion: a codes .npy (T, n + m), a folder of registration folders (a batch of
//    register_batch_item: their code.npy, sorted by name), or a folder of frames (.obj/.ply,
//    sorted by name: meshes in the template's connectivity are encoded exactly by least
//    squares, scans are registered);
//  * the target: any latent input (model/latent_input.hpp).
// Scans are registered into DIR/motion/<frame>/ and DIR/target/ (registration folders), so a
// later transfer can take those folders as its motion and target.
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

struct MotionInput {
  std::vector<LatentInput> frames;
  std::string kind;  // "codes", "registrations" or "meshes"
};

// Reads and checks every frame now (before any registration). Throws InputError naming the
// path.
MotionInput read_motion_input(const std::string& path, const LatentModel& model, PreAlignment alignment);

struct TransferCodes {
  std::vector<Eigen::VectorXd> motion;  // one code per frame
  Eigen::VectorXd target;
  int registered = 0;  // motion frames that were scans
  int encoded = 0;     // motion frames that were template-connectivity meshes
  std::optional<LatentContext> context;  // the registrations' context (none: no input was a scan)
};

// The codes of the motion and the target, registering their scans (options.label names each
// registration) into the existing folder `dir`; `model_path` and `png` as
// write_registration_folder.
TransferCodes transfer_codes(const LatentModel& model, MotionInput& motion, LatentInput& target,
                             const std::string& target_path, RegistrationOptions options,
                             const std::string& dir, const std::string& model_path, bool png);

}  // namespace baresa
