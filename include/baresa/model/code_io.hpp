#pragma once
// Latent codes on disk: NPY float64 arrays of a model's code size n + m.
//   one code:  shape (n+m,) or (1, n+m)     (register's code.npy)
//   codes:     shape (K, n+m)               (interpolate/extrapolate/transfer's codes.npy)
// Readers check the shape against the model and every entry for finiteness, and throw
// InputError naming the file.
#include <Eigen/Core>
#include <baresa/model/latent_model.hpp>
#include <string>
#include <vector>

namespace baresa {

Eigen::VectorXd read_code(const std::string& path, const LatentModel& model);
std::vector<Eigen::VectorXd> read_codes(const std::string& path, const LatentModel& model);
void write_code(const std::string& path, const Eigen::VectorXd& code);
void write_codes(const std::string& path, const std::vector<Eigen::VectorXd>& codes);

// Whether a path names a code: a .npy file, or a folder (a registration folder with code.npy).
bool is_code_path(const std::string& path);
// The code of a .npy file or of a registration folder's code.npy.
Eigen::VectorXd code_from_path(const std::string& path, const LatentModel& model);

}  // namespace baresa
