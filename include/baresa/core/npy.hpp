#pragma once
// NumPy .npy arrays: format 1.0/2.0 (3.0 read too), little-endian, C order; float32, float64,
// int32, int64. Values are held as double (exact for the integer types up to 2^53).
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace baresa {

enum class NpyType { Float32, Float64, Int32, Int64 };

struct NpyArray {
  std::vector<std::int64_t> shape;
  NpyType type = NpyType::Float64;  // the type it was stored as
  std::vector<double> data;         // C order

  std::int64_t size() const;
  // Rows x cols view for 2-D arrays (or 1-D as a column); throws InputError otherwise.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> matrix() const;
};

// The shape is checked against the bytes that follow the header before allocation.
NpyArray read_npy(const std::string& path);
NpyArray read_npy(std::istream& in, const std::string& name);
// Written atomically. Integer types are written from the rounded values.
void write_npy(const std::string& path, const NpyArray& array);
void write_npy(const std::string& path,
               const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                    Eigen::RowMajor>>& matrix,
               NpyType type = NpyType::Float64);

// An (n, 3) float array as vertex positions (validated: finite).
Vertices read_npy_vertices(const std::string& path);

}  // namespace baresa
