#include <algorithm>
#include <array>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <vector>


namespace baresa {

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

Eigen::VectorXd read_vertex_scalars(const std::string& path, Eigen::Index vertices) {
  if (lower_extension(path) == "ply") {
    const Eigen::VectorXd v = read_ply_vertex_scalar(path);
    if (v.size() != vertices)
      throw InputError(path + ": " + std::to_string(v.size()) + " scalars for a mesh of " +
                       std::to_string(vertices) + " vertices");
    return v;
  }
  const NpyArray a = read_npy(path);
  const bool column = a.shape.size() == 1 || (a.shape.size() == 2 && a.shape[1] == 1);
  if (!column) throw InputError(path + ": expected one scalar per vertex, shape (n,) or (n, 1)");
  if (a.size() != vertices)
    throw InputError(path + ": " + std::to_string(a.size()) + " scalars for a mesh of " +
                     std::to_string(vertices) + " vertices");
  return Eigen::Map<const Eigen::VectorXd>(a.data.data(), a.size());
}

namespace {

// File text quoted in a message: printable ASCII only (errors are one line), at most 60 chars.
std::string excerpt(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return text.size() > 60 ? out + "..." : out;
}

void require_readable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
}

// ---- OBJ -------------------------------------------------------------------------------------

// OBJ is parsed here line by line: "v x y z" (correctly rounded strtod, so round trips are
// exact) and "f a b c ..." (1-based or negative relative indices, "a/t/n" forms; polygons
// fan-triangulated as in PLY). Everything else (vt, vn, o, g, usemtl, ...) is ignored.
// Strict: non-finite coordinates, missing coordinates and out-of-range indices are errors
// naming the line. Memory is bounded by the input: every stored value came from its bytes.
// Not tinyobjloader (2.0.0rc10, Debian's): it reads "v 0 0" as the vertex (0, 0, 0), so a
// missing coordinate cannot be detected once it has parsed, and without its triangulation it
// keeps a face's corner count in 8 bits (a 300-gon comes back with 44 corners). The tests
// "three coordinates" (test_io.cpp, bad_vertex.obj) and polygon_300.obj (test_reliability.cpp)
// hold this reader to both.
Mesh parse_obj(std::istream& in, const std::string& path) {
  std::vector<double> coordinates;
  std::vector<std::array<int, 3>> faces;
  std::vector<int> polygon;
  std::string line;
  long long line_no = 0, vertices = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string::npos || line[i] == '#') continue;
    // A vertex or face line that the file's end cuts off (no newline after it): the file was
    // truncated, and what the line still holds ("f 1 2 3" of "f 1 2 34") proves nothing.
    const bool element = line.compare(i, 2, "v ") == 0 || line.compare(i, 2, "v\t") == 0 ||
                         line.compare(i, 2, "f ") == 0 || line.compare(i, 2, "f\t") == 0;
    if (element && in.eof())
      throw InputError(where() + "the file ends inside this line (cut off?); every line of an OBJ ends with a newline");
    if (line.compare(i, 2, "v ") == 0 || line.compare(i, 2, "v\t") == 0) {
      const char* p = line.c_str() + i + 1;
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        const double x = std::strtod(p, &end);
        if (end == p) throw InputError(where() + "vertex needs three coordinates");
        if (!std::isfinite(x)) throw InputError(where() + "non-finite vertex coordinate");
        coordinates.push_back(x);
        p = end;
      }
      if (++vertices > std::numeric_limits<int>::max())
        throw InputError(where() + "more vertices than a 32-bit face index can address");
    } else if (line.compare(i, 2, "f ") == 0 || line.compare(i, 2, "f\t") == 0) {
      std::istringstream ss(line.substr(i + 1));
      std::string tok;
      polygon.clear();
      while (ss >> tok) {
        char* end = nullptr;
        errno = 0;
        const long long idx = std::strtoll(tok.c_str(), &end, 10);
        if (end == tok.c_str() || (*end != '\0' && *end != '/') || errno == ERANGE || tok.back() == '/')
          throw InputError(where() + "bad face index '" + excerpt(tok) + "'");
        const long long zero_based = idx > 0 ? idx - 1 : vertices + idx;
        if (idx == 0 || zero_based < 0 || zero_based >= vertices)
          throw InputError(where() + "face index " + std::to_string(idx) + " out of range (" +
                           std::to_string(vertices) + " vertices so far)");
        polygon.push_back(static_cast<int>(zero_based));
      }
      if (polygon.size() < 3) throw InputError(where() + "face with fewer than three vertices");
      for (size_t j = 1; j + 1 < polygon.size(); ++j)  // fan (a, b, c), (a, c, d), ...
        faces.push_back({polygon[0], polygon[j], polygon[j + 1]});
    }
  }
  if (in.bad()) throw InputError(path + ": read error");
  if (vertices == 0) throw InputError(path + ": no vertices");
  if (faces.empty()) throw InputError(path + ": mesh has no faces");
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(vertices), 3);
  std::copy(coordinates.begin(), coordinates.end(), mesh.V.data());
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<Eigen::Index>(f), k) = faces[f][k];
  validate(mesh, path);
  return mesh;
}

// ---- PLY -------------------------------------------------------------------------------------

enum class PlyScalar { I8, U8, I16, U16, I32, U32, F32, F64 };

PlyScalar ply_scalar(const std::string& t, const std::string& path) {
  if (t == "char" || t == "int8") return PlyScalar::I8;
  if (t == "uchar" || t == "uint8") return PlyScalar::U8;
  if (t == "short" || t == "int16") return PlyScalar::I16;
  if (t == "ushort" || t == "uint16") return PlyScalar::U16;
  if (t == "int" || t == "int32") return PlyScalar::I32;
  if (t == "uint" || t == "uint32") return PlyScalar::U32;
  if (t == "float" || t == "float32") return PlyScalar::F32;
  if (t == "double" || t == "float64") return PlyScalar::F64;
  throw InputError(path + ": unknown PLY property type '" + excerpt(t) + "'");
}

size_t scalar_size(PlyScalar s) {
  switch (s) {
    case PlyScalar::I8: case PlyScalar::U8: return 1;
    case PlyScalar::I16: case PlyScalar::U16: return 2;
    case PlyScalar::I32: case PlyScalar::U32: case PlyScalar::F32: return 4;
    case PlyScalar::F64: return 8;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyScalar count_type = PlyScalar::U8;
  PlyScalar type = PlyScalar::F32;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

class PlyValueReader {
 public:
  PlyValueReader(std::istream& in, PlyFormat format, const std::string& path)
      : in_(in), format_(format), path_(path) {}

  // One value; `where` names the element and index for errors.
  double read(PlyScalar t, const std::string& where) {
    if (format_ == PlyFormat::Ascii) {
      std::string tok;
      if (!(in_ >> tok)) throw InputError(path_ + ": unexpected end of data in " + where);
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0')
        throw InputError(path_ + ": bad number '" + excerpt(tok) + "' in " + where);
      return v;
    }
    unsigned char b[8];
    const size_t n = scalar_size(t);
    if (!in_.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(n)))
      throw InputError(path_ + ": truncated binary data in " + where);
    if (format_ == PlyFormat::BinaryBE) std::reverse(b, b + n);  // host is little-endian
    switch (t) {
      case PlyScalar::I8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case PlyScalar::U8: return b[0];
      case PlyScalar::I16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyScalar::U16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyScalar::I32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyScalar::U32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyScalar::F32: { float v; std::memcpy(&v, b, 4); return v; }
      case PlyScalar::F64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }

 private:
  std::istream& in_;
  PlyFormat format_;
  const std::string& path_;
};

bool is_integer_type(PlyScalar t) { return t != PlyScalar::F32 && t != PlyScalar::F64; }

// Bytes left in the stream from the current position (seekable streams: files, strings).
std::uint64_t remaining_bytes(std::istream& in) {
  const auto here = in.tellg();
  if (here < 0) return std::numeric_limits<std::uint64_t>::max();  // not seekable: no bound
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  return end > here ? static_cast<std::uint64_t>(end - here) : 0;
}

// Every count in the header must be backed by data before anything is allocated: an element
// needs at least its scalar sizes (binary; a list at least its count, a face list also three
// indices) or two characters per value (ASCII: a digit and a separator).
void check_ply_counts(const std::vector<PlyElement>& elements, PlyFormat format,
                      std::uint64_t available, const std::string& path) {
  long double needed = 0;
  for (const PlyElement& e : elements) {
    if (e.count > 0 && e.properties.empty())
      throw InputError(path + ": PLY element '" + excerpt(e.name) + "' has no properties");
    std::uint64_t per = 0;
    for (const PlyProperty& p : e.properties) {
      const std::uint64_t min_list = (e.name == "face" && p.is_list) ? 3 : 0;
      if (format == PlyFormat::Ascii)
        per += 2 * (1 + (p.is_list ? min_list : 0));
      else
        per += p.is_list ? scalar_size(p.count_type) + min_list * scalar_size(p.type)
                         : scalar_size(p.type);
    }
    const long double element_bytes = static_cast<long double>(e.count) * per;
    needed += element_bytes;
    // ASCII: the last value of the file needs no separator.
    if (needed > static_cast<long double>(available) + 1) {
      // element_bytes may exceed 2^64 (9e18 elements of 8+ bytes): printed, not converted.
      char bytes[64];
      std::snprintf(bytes, sizeof bytes, "%.0Lf", element_bytes);
      throw InputError(path + ": PLY header announces " + std::to_string(e.count) + " '" +
                       excerpt(e.name) + "' elements (at least " + bytes + " bytes) but only " +
                       std::to_string(available) + " bytes follow the header");
    }
  }
}

}  // namespace

MeshFormat mesh_format_from_path(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw InputError(path + ": is a directory, expected a mesh file (.obj, .ply or .npy)");
  const std::string ext = lower_extension(path);
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "npy") return MeshFormat::Npy;
  throw InputError(path + ": unknown mesh format (expected .obj, .ply or .npy)");
}

Mesh read_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return read_obj(in, path);
}

Mesh read_obj(std::istream& in, const std::string& name) { return parse_obj(in, name); }

Mesh read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return read_ply(in, path);
}

namespace {

// A PLY header: the body's format and its elements with their properties.
struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
};

// A property line of the header (after the word "property").
PlyProperty read_ply_property(std::istringstream& ss, const std::string& path) {
  PlyProperty p;
  std::string t;
  ss >> t;
  if (t == "list") {
    std::string ct, it;
    ss >> ct >> it >> p.name;
    p.is_list = true;
    p.count_type = ply_scalar(ct, path);
    p.type = ply_scalar(it, path);
  } else {
    p.type = ply_scalar(t, path);
    ss >> p.name;
  }
  return p;
}

// The header, from the line after "ply" to end_header.
PlyHeader read_ply_header(std::istream& in, const std::string& path) {
  PlyHeader h;
  bool have_format = false;
  std::string line;
  int line_no = 1;
  for (;;) {
    if (!std::getline(in, line)) throw InputError(path + ": PLY header has no end_header");
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    const auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
    if (word == "end_header") break;
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string f, version;
      ss >> f >> version;
      if (f == "ascii") h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian") h.format = PlyFormat::BinaryLE;
      else if (f == "binary_big_endian") h.format = PlyFormat::BinaryBE;
      else throw InputError(where() + "unknown PLY format '" + excerpt(f) + "'");
      have_format = true;
    } else if (word == "element") {
      PlyElement e;
      std::string count;
      if (!(ss >> e.name >> count)) throw InputError(where() + "bad element line");
      char* end = nullptr;
      errno = 0;
      e.count = std::strtoll(count.c_str(), &end, 10);
      if (end == count.c_str() || *end != '\0' || e.count < 0 || errno == ERANGE)
        throw InputError(where() + "bad element count '" + excerpt(count) + "'");
      h.elements.push_back(e);
    } else if (word == "property") {
      if (h.elements.empty()) throw InputError(where() + "property before any element");
      const PlyProperty p = read_ply_property(ss, path);
      if (p.name.empty()) throw InputError(where() + "property without a name");
      h.elements.back().properties.push_back(p);
    } else {
      throw InputError(where() + "unexpected PLY header line '" + excerpt(word) + "'");
    }
  }
  if (!have_format) throw InputError(path + ": PLY header has no format line");
  return h;
}

// Which properties of an element the reader keeps (-1: none): the vertex coordinates and
// scalar, the face's index list.
struct PlyColumns {
  bool is_vertex = false, is_face = false;
  int ix = -1, iy = -1, iz = -1, iface = -1, iscalar = -1;
};

PlyColumns ply_columns(const PlyElement& e, const std::string& scalar_name, bool want_scalar) {
  PlyColumns c;
  c.is_vertex = e.name == "vertex";
  c.is_face = e.name == "face";
  for (size_t k = 0; k < e.properties.size(); ++k) {
    const auto& p = e.properties[k];
    if (c.is_vertex && !p.is_list) {
      if (p.name == "x") c.ix = static_cast<int>(k);
      if (p.name == "y") c.iy = static_cast<int>(k);
      if (p.name == "z") c.iz = static_cast<int>(k);
      const bool coordinate = p.name == "x" || p.name == "y" || p.name == "z";
      if (want_scalar && c.iscalar < 0 && (scalar_name.empty() ? !coordinate : p.name == scalar_name))
        c.iscalar = static_cast<int>(k);
    }
    if (c.is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
      c.iface = static_cast<int>(k);
  }
  return c;
}

// The checks of a vertex or face element before its body is read; sizes the vertices (and
// the scalar) for a vertex element.
void start_ply_element(const PlyElement& e, const PlyColumns& c, const std::string& path,
                       const std::string& scalar_name, Mesh& mesh, Eigen::VectorXd* scalar) {
  if (c.is_vertex) {
    if (c.ix < 0 || c.iy < 0 || c.iz < 0) throw InputError(path + ": PLY vertex element lacks x, y or z");
    for (int k : {c.ix, c.iy, c.iz})
      if (is_integer_type(e.properties[static_cast<size_t>(k)].type))
        throw InputError(path + ": PLY vertex coordinates must be float or double");
    mesh.V.resize(e.count, 3);
    if (scalar) {
      if (c.iscalar < 0)
        throw InputError(path + ": PLY vertex element has no scalar property" +
                         (scalar_name.empty() ? std::string() : " '" + scalar_name + "'"));
      scalar->resize(e.count);
    }
  }
  if (c.is_face) {
    if (c.iface < 0)
      throw InputError(path + ": PLY face element has no list 'vertex_indices' or 'vertex_index'");
    const auto& p = e.properties[static_cast<size_t>(c.iface)];
    if (!is_integer_type(p.type) || !is_integer_type(p.count_type))
      throw InputError(path + ": PLY face indices must be integers");
  }
}

// One face's index list, range-checked (a uint32 index may not fit an int; `vertices` < 0:
// the vertices are not read yet), then fan-triangulated into faces.
void add_ply_face(const std::vector<double>& list, long long vertices, const std::string& path,
                  const std::string& where, std::vector<std::array<int, 3>>& faces) {
  const size_t n = list.size();
  if (n < 3) throw InputError(path + ": " + where + " has fewer than three vertices");
  const bool have_vertices = vertices >= 0;
  const double limit = have_vertices ? static_cast<double>(vertices)
                                     : static_cast<double>(std::numeric_limits<int>::max());
  for (double x : list)
    if (x < 0 || x >= limit)
      throw InputError(path + ": " + where + " references vertex " +
                       std::to_string(static_cast<long long>(x)) +
                       (have_vertices ? " but there are only " + std::to_string(vertices) + " vertices"
                                      : std::string(" (out of range)")));
  for (size_t j = 1; j + 1 < n; ++j)
    faces.push_back({static_cast<int>(list[0]), static_cast<int>(list[j]), static_cast<int>(list[j + 1])});
}

// The body of one element: every property of every item read in order, the kept ones stored.
void read_ply_element(const PlyElement& e, const PlyColumns& c, PlyValueReader& reader, const std::string& path,
                      bool have_vertices, Mesh& mesh, Eigen::VectorXd* scalar,
                      std::vector<std::array<int, 3>>& faces) {
  std::vector<double> list;
  for (long long i = 0; i < e.count; ++i) {
    const std::string where = "element '" + excerpt(e.name) + "' " + std::to_string(i);
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const auto& p = e.properties[k];
      if (!p.is_list) {
        const double v = reader.read(p.type, where);
        if (c.is_vertex) {
          if (static_cast<int>(k) == c.ix) mesh.V(i, 0) = v;
          if (static_cast<int>(k) == c.iy) mesh.V(i, 1) = v;
          if (static_cast<int>(k) == c.iz) mesh.V(i, 2) = v;
          if (static_cast<int>(k) == c.iscalar) (*scalar)[i] = v;
        }
        continue;
      }
      const double count = reader.read(p.count_type, where);
      if (count < 0 || count > 1e6 || count != std::floor(count))
        throw InputError(path + ": bad list length in " + where);
      const size_t n = static_cast<size_t>(count);
      list.resize(n);
      for (size_t j = 0; j < n; ++j) list[j] = reader.read(p.type, where);
      if (c.is_face && static_cast<int>(k) == c.iface)
        add_ply_face(list, have_vertices ? static_cast<long long>(mesh.V.rows()) : -1, path, where, faces);
    }
  }
}

// The PLY reader; when `scalar` is given it also collects the vertex property `scalar_name`
// (empty: the first non-list vertex property other than x, y, z).
Mesh read_ply_impl(std::istream& in, const std::string& path, const std::string& scalar_name,
                   Eigen::VectorXd* scalar) {
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    throw InputError(path + ": not a PLY file (first line is not 'ply')");
  const PlyHeader header = read_ply_header(in, path);
  check_ply_counts(header.elements, header.format, remaining_bytes(in), path);

  Mesh mesh;
  bool have_vertices = false, have_faces = false;
  PlyValueReader reader(in, header.format, path);
  std::vector<std::array<int, 3>> faces;
  for (const PlyElement& e : header.elements) {
    const PlyColumns c = ply_columns(e, scalar_name, scalar != nullptr);
    start_ply_element(e, c, path, scalar_name, mesh, scalar);
    have_vertices = have_vertices || c.is_vertex;
    have_faces = have_faces || c.is_face;
    read_ply_element(e, c, reader, path, have_vertices, mesh, scalar, faces);
  }
  if (!have_vertices) throw InputError(path + ": PLY file has no vertex element");
  if (!have_faces || faces.empty()) throw InputError(path + ": mesh has no faces");
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<Eigen::Index>(f), k) = faces[f][k];
  validate(mesh, path);
  return mesh;
}
}  // namespace

Mesh read_ply(std::istream& in, const std::string& path) {
  return read_ply_impl(in, path, {}, nullptr);
}

Eigen::VectorXd read_ply_vertex_scalar(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  Eigen::VectorXd values;
  read_ply_impl(in, path, name, &values);
  return values;
}

Mesh read_mesh(const std::string& path) {
  switch (mesh_format_from_path(path)) {
    case MeshFormat::Obj: {
      require_readable(path);
      // A PLY file under an .obj name would read as "no vertices": say what it is.
      std::ifstream in(path, std::ios::binary);
      char head[4] = {0, 0, 0, 0};
      in.read(head, 4);
      if (in.gcount() == 4 && std::string(head, 3) == "ply" && (head[3] == '\n' || head[3] == '\r'))
        throw InputError(path + ": is a PLY file named .obj (rename it to .ply)");
      return read_obj(path);
    }
    case MeshFormat::Ply: return read_ply(path);
    case MeshFormat::Npy:
      throw InputError(path + ": an NPY file holds vertex positions only, not a mesh with faces");
  }
  return {};
}

void write_obj(const std::string& path, const Mesh& mesh) {
  AtomicFile file(path, /*binary=*/false);
  auto& out = file.stream();
  out << "# written by baresa\n";
  char buf[96];
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
    out << buf;
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    out << "f " << mesh.F(f, 0) + 1 << ' ' << mesh.F(f, 1) + 1 << ' ' << mesh.F(f, 2) + 1 << '\n';
  file.commit();
}

void write_ply(const std::string& path, const Mesh& mesh) {
  write_ply_with_scalar(path, mesh, {}, Eigen::VectorXd());
}

void write_ply_with_scalar(const std::string& path, const Mesh& mesh, const std::string& name,
                           const Eigen::VectorXd& values) {
  const bool with_scalar = !name.empty();
  if (with_scalar && values.size() != mesh.V.rows())
    throw InputError(path + ": " + std::to_string(values.size()) + " scalars for a mesh of " +
                     std::to_string(mesh.V.rows()) + " vertices");
  AtomicFile file(path);
  auto& out = file.stream();
  out << "ply\nformat binary_little_endian 1.0\ncomment written by baresa\n"
      << "element vertex " << mesh.V.rows() << "\nproperty double x\nproperty double y\n"
      << "property double z\n";
  if (with_scalar) out << "property double " << name << "\n";
  out << "element face " << mesh.F.rows()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double v = mesh.V(i, k);
      out.write(reinterpret_cast<const char*>(&v), 8);
    }
    if (with_scalar) {
      const double v = values[i];
      out.write(reinterpret_cast<const char*>(&v), 8);
    }
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = mesh.F(f, k);
      out.write(reinterpret_cast<const char*>(&v), 4);
    }
  }
  file.commit();
}

void write_mesh(const std::string& path, const Mesh& mesh) {
  switch (mesh_format_from_path(path)) {
    case MeshFormat::Obj: write_obj(path, mesh); return;
    case MeshFormat::Ply: write_ply(path, mesh); return;
    case MeshFormat::Npy: write_npy(path, mesh.V); return;
  }
}

}  // namespace baresa
