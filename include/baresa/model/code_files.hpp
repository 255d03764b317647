#pragma once
// Latent code files (.npy) that interpolate, extrapolate, transfer and generate read: one code
// of n+m entries as shape (n+m,) or (1, n+m), or K codes as (K, n+m). Anything else (another
// shape, a non-finite entry, a malformed NPY file) is an InputError naming the file.
#include <Eigen/Core>
#include <istream>
#include <string>
#include <vector>

namespace baresa {

Eigen::VectorXd read_code_npy(const std::string& path, int code_size);
std::vector<Eigen::VectorXd> read_codes_npy(const std::string& path, int code_size);
// From a stream; `name` is the file name for messages.
Eigen::VectorXd read_code_npy(std::istream& in, const std::string& name, int code_size);
std::vector<Eigen::VectorXd> read_codes_npy(std::istream& in, const std::string& name, int code_size);

}  // namespace baresa
