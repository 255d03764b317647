#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/npy.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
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

// File text quoted in a message: printable ASCII only (errors are one line), at most 60 chars.
std::string excerpt(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return text.size() > 60 ? out + "..." : out;
}

// Bytes left in the stream from the current position (no bound if it cannot seek).
std::uint64_t remaining_bytes(std::istream& in) {
  const auto here = in.tellg();
  if (here < 0) return std::numeric_limits<std::uint64_t>::max() / 8;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  return end > here ? static_cast<std::uint64_t>(end - here) : 0;
}

// The value of 'key' in the header dict: with open/close delimiters, the text between them;
// with open == 0, the rest of the header after the colon (the caller checks its start).
std::string header_field(const std::string& header, const std::string& key, char open,
                         char close, const std::string& path) {
  const std::string quoted = "'" + key + "'";
  size_t i = header.find(quoted);
  if (i == std::string::npos) throw InputError(path + ": NPY header has no " + key);
  i = header.find_first_not_of(" \t", i + quoted.size());
  if (i == std::string::npos || header[i] != ':')
    throw InputError(path + ": NPY header: no ':' after " + key);
  i = header.find_first_not_of(" \t", i + 1);
  if (i == std::string::npos) throw InputError(path + ": NPY header: no value for " + key);
  if (open == 0) return header.substr(i);
  const size_t end = header[i] == open ? header.find(close, i + 1) : std::string::npos;
  if (end == std::string::npos) throw InputError(path + ": NPY header: bad value for " + key);
  return header.substr(i + 1, end - i - 1);
}

// The header dict's text after the magic, the version and the header length.
std::string read_npy_header(std::istream& in, const std::string& path) {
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
  return header;
}

// The extents of the shape tuple's text (between its parentheses).
std::vector<std::int64_t> npy_shape(const std::string& s, const std::string& path) {
  std::vector<std::int64_t> shape;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    const std::string tok = item.substr(first, item.find_last_not_of(" \tL") - first + 1);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (end == tok.c_str() || end != tok.c_str() + tok.size() || v < 0 || errno == ERANGE)
      throw InputError(path + ": bad NPY shape '" + excerpt(s) + "'");
    shape.push_back(v);
  }
  return shape;
}

// `count` little-endian values of `type` from raw, as doubles.
std::vector<double> npy_values(const std::vector<char>& raw, NpyType type, std::int64_t count) {
  std::vector<double> data(static_cast<size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    const char* p = raw.data() + static_cast<size_t>(i) * type_size(type);
    switch (type) {
      case NpyType::Float32: { float v; std::memcpy(&v, p, 4); data[i] = v; break; }
      case NpyType::Float64: { double v; std::memcpy(&v, p, 8); data[i] = v; break; }
      case NpyType::Int32: { std::int32_t v; std::memcpy(&v, p, 4); data[i] = v; break; }
      case NpyType::Int64: { std::int64_t v; std::memcpy(&v, p, 8); data[i] = static_cast<double>(v); break; }
    }
  }
  return data;
}

}  // namespace

std::int64_t NpyArray::size() const {
  // Zero if any extent is zero (then the others may be anything read_npy accepted), else the
  // product, which must fit: an InputError instead of a signed overflow.
  for (auto s : shape)
    if (s == 0) return 0;
  std::int64_t n = 1;
  for (auto s : shape) {
    if (s < 0 || n > std::numeric_limits<std::int64_t>::max() / s)
      throw InputError("NPY shape: the number of elements overflows 64 bits");
    n *= s;
  }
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
  return read_npy(in, path);
}

NpyArray read_npy(std::istream& in, const std::string& path) {
  const std::string header = read_npy_header(in, path);

  // The header is a Python dict literal; only its three keys are read (no std::regex: its
  // recursive matcher overflows the stack on long headers).
  const std::string d = header_field(header, "descr", '\'', '\'', path);
  NpyArray a;
  if (d == "<f4" || d == "=f4" || d == "f4") a.type = NpyType::Float32;
  else if (d == "<f8" || d == "=f8" || d == "f8") a.type = NpyType::Float64;
  else if (d == "<i4" || d == "=i4" || d == "i4") a.type = NpyType::Int32;
  else if (d == "<i8" || d == "=i8" || d == "i8") a.type = NpyType::Int64;
  else
    throw InputError(path + ": unsupported NPY dtype '" + excerpt(d) +
                     "' (float32, float64, int32, int64, little-endian only)");
  const std::string order = header_field(header, "fortran_order", 0, 0, path);
  if (order.compare(0, 4, "True") == 0)
    throw InputError(path + ": Fortran-order NPY arrays are not supported");
  if (order.compare(0, 5, "False") != 0)
    throw InputError(path + ": NPY header has no fortran_order True or False");
  const std::string shape_text = header_field(header, "shape", '(', ')', path);
  a.shape = npy_shape(shape_text, path);
  // The element count must be backed by the bytes after the header before allocating
  // (products are formed without overflow: stop once past what the file holds).
  const std::uint64_t available = remaining_bytes(in);
  const std::uint64_t limit = available / type_size(a.type);
  std::uint64_t count_u = 1;
  bool too_many = false;
  for (auto d : a.shape) {
    const auto du = static_cast<std::uint64_t>(d);
    if (du == 0) { count_u = 0; too_many = false; break; }
    if (too_many || count_u > limit / du) too_many = true;
    else count_u *= du;
  }
  if (too_many)
    throw InputError(path + ": truncated NPY data (shape '" + excerpt(shape_text) +
                     "' needs more than the " + std::to_string(available) +
                     " bytes that follow the header)");
  const auto count = static_cast<std::int64_t>(count_u);
  const size_t bytes = static_cast<size_t>(count) * type_size(a.type);
  std::vector<char> raw(bytes);
  if (bytes && !in.read(raw.data(), static_cast<std::streamsize>(bytes)))
    throw InputError(path + ": truncated NPY data (expected " + std::to_string(bytes) +
                     " bytes for shape with " + std::to_string(count) + " elements)");
  a.data = npy_values(raw, a.type, count);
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
