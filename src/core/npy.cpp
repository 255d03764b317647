#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/npy.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace baresa {
namespace {

size_t type_size(NpyType t) {
  return (t == NpyType::Float32 || t == NpyType::Int32) ? 4 : 8;
}

const char* descr(NpyType t) {
  switch (t) {
    case NpyType::Float32: return "<f4";
    case NpyType::Float64: return "<f8";
    case NpyType::Int32: return "<i4";
    case NpyType::Int64: return "<i8";
  }
  return "";
}

}  // namespace

std::int64_t NpyArray::size() const {
  std::int64_t n = 1;
  for (auto s : shape) n *= s;
  return n;
}

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> NpyArray::matrix() const {
  if (shape.size() > 2 || shape.empty())
    throw InputError("array of rank " + std::to_string(shape.size()) + " where a matrix was expected");
  const Eigen::Index rows = shape[0];
  const Eigen::Index cols = shape.size() == 2 ? shape[1] : 1;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(rows, cols);
  std::copy(data.begin(), data.end(), m.data());
  return m;
}

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (std::filesystem::is_directory(path))
    throw InputError(path + ": is a directory, expected an .npy file");
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw InputError(path + ": not an NPY file (bad magic)");
  const int major = static_cast<unsigned char>(magic[6]);
  size_t header_len = 0;
  if (major == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) throw InputError(path + ": truncated NPY header");
    header_len = b[0] | (b[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) throw InputError(path + ": truncated NPY header");
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<size_t>(b[3]) << 24);
  } else {
    throw InputError(path + ": unsupported NPY format version " + std::to_string(major));
  }
  if (header_len > (1u << 20)) throw InputError(path + ": NPY header too long");
  std::string header(header_len, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_len)))
    throw InputError(path + ": truncated NPY header");

  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr'\\s*:\\s*'([^']*)'")))
    throw InputError(path + ": NPY header has no descr");
  const std::string d = m[1];
  NpyArray a;
  if (d == "<f4" || d == "=f4" || d == "f4") a.type = NpyType::Float32;
  else if (d == "<f8" || d == "=f8" || d == "f8") a.type = NpyType::Float64;
  else if (d == "<i4" || d == "=i4" || d == "i4") a.type = NpyType::Int32;
  else if (d == "<i8" || d == "=i8" || d == "i8") a.type = NpyType::Int64;
  else
    throw InputError(path + ": unsupported NPY dtype '" + d +
                     "' (float32, float64, int32, int64, little-endian only)");
  if (!std::regex_search(header, m, std::regex("'fortran_order'\\s*:\\s*(True|False)")))
    throw InputError(path + ": NPY header has no fortran_order");
  if (m[1] == "True") throw InputError(path + ": Fortran-order NPY arrays are not supported");
  if (!std::regex_search(header, m, std::regex("'shape'\\s*:\\s*\\(([^)]*)\\)")))
    throw InputError(path + ": NPY header has no shape");
  {
    std::string s = m[1];
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto first = item.find_first_not_of(" \t");
      if (first == std::string::npos) continue;
      const std::string tok = item.substr(first, item.find_last_not_of(" \tL") - first + 1);
      char* end = nullptr;
      const long long v = std::strtoll(tok.c_str(), &end, 10);
      if (end == tok.c_str() || v < 0) throw InputError(path + ": bad NPY shape '" + s + "'");
      a.shape.push_back(v);
    }
  }
  const std::int64_t count = a.size();
  if (count < 0 || count > (std::int64_t(1) << 34)) throw InputError(path + ": NPY array too large");
  const size_t bytes = static_cast<size_t>(count) * type_size(a.type);
  std::vector<char> raw(bytes);
  if (bytes && !in.read(raw.data(), static_cast<std::streamsize>(bytes)))
    throw InputError(path + ": truncated NPY data (expected " + std::to_string(bytes) +
                     " bytes for shape with " + std::to_string(count) + " elements)");
  a.data.resize(static_cast<size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    const char* p = raw.data() + static_cast<size_t>(i) * type_size(a.type);
    switch (a.type) {
      case NpyType::Float32: { float v; std::memcpy(&v, p, 4); a.data[i] = v; break; }
      case NpyType::Float64: { double v; std::memcpy(&v, p, 8); a.data[i] = v; break; }
      case NpyType::Int32: { std::int32_t v; std::memcpy(&v, p, 4); a.data[i] = v; break; }
      case NpyType::Int64: { std::int64_t v; std::memcpy(&v, p, 8); a.data[i] = static_cast<double>(v); break; }
    }
  }
  return a;
}

void write_npy(const std::string& path, const NpyArray& a) {
  if (static_cast<std::int64_t>(a.data.size()) != a.size())
    throw InputError(path + ": NPY shape does not match the data size");
  std::string shape = "(";
  for (size_t i = 0; i < a.shape.size(); ++i) {
    shape += std::to_string(a.shape[i]);
    if (a.shape.size() == 1 || i + 1 < a.shape.size()) shape += ",";
    if (i + 1 < a.shape.size()) shape += " ";
  }
  shape += ")";
  std::string header = std::string("{'descr': '") + descr(a.type) +
                       "', 'fortran_order': False, 'shape': " + shape + ", }";
  // Total header (10 bytes of preamble + dict + padding + '\n') is a multiple of 64.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  AtomicFile file(path);
  auto& out = file.stream();
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff),
                                static_cast<unsigned char>(header.size() >> 8)};
  out.write(reinterpret_cast<const char*>(len), 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  for (double v : a.data) {
    switch (a.type) {
      case NpyType::Float32: { float x = static_cast<float>(v); out.write(reinterpret_cast<const char*>(&x), 4); break; }
      case NpyType::Float64: { out.write(reinterpret_cast<const char*>(&v), 8); break; }
      case NpyType::Int32: { std::int32_t x = static_cast<std::int32_t>(std::llround(v)); out.write(reinterpret_cast<const char*>(&x), 4); break; }
      case NpyType::Int64: { std::int64_t x = std::llround(v); out.write(reinterpret_cast<const char*>(&x), 8); break; }
    }
  }
  file.commit();
}

void write_npy(const std::string& path,
               const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                    Eigen::RowMajor>>& matrix,
               NpyType type) {
  NpyArray a;
  a.type = type;
  a.shape = {matrix.rows(), matrix.cols()};
  a.data.resize(static_cast<size_t>(matrix.size()));
  for (Eigen::Index i = 0; i < matrix.rows(); ++i)
    for (Eigen::Index j = 0; j < matrix.cols(); ++j)
      a.data[static_cast<size_t>(i * matrix.cols() + j)] = matrix(i, j);
  write_npy(path, a);
}

Vertices read_npy_vertices(const std::string& path) {
  const NpyArray a = read_npy(path);
  if (a.shape.size() != 2 || a.shape[1] != 3)
    throw InputError(path + ": expected an (n, 3) array of vertex positions");
  Vertices V(a.shape[0], 3);
  std::copy(a.data.begin(), a.data.end(), V.data());
  validate_vertices(V, path);
  return V;
}

}  // namespace baresa
