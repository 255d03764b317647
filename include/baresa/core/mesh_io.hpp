#pragma once
// Mesh files. Readers: OBJ (polygons fan-triangulated), PLY (ascii, binary little and big
// endian; polygons fan-triangulated), NPY (an n x 3 vertex array only: no faces). Writers:
// OBJ, binary little-endian PLY. Every reader validates strictly and throws InputError with a
// one-line message naming the file and, where known, the line or element. Every count in a
// header is checked against the bytes that follow before anything is allocated, so a
// corrupt or hostile header is an InputError, never an allocation failure.
#include <baresa/core/mesh.hpp>
#include <istream>
#include <string>

namespace baresa {

enum class MeshFormat { Obj, Ply, Npy };

// From the extension (case-insensitive); throws InputError for anything else.
MeshFormat mesh_format_from_path(const std::string& path);
// The file name's extension in lower case, without the dot ("" when it has none).
std::string lower_extension(const std::string& path);

Mesh read_mesh(const std::string& path);
Mesh read_obj(const std::string& path);
Mesh read_ply(const std::string& path);
// The same readers on a stream (seekable for the PLY size checks); `name` prefixes errors.
Mesh read_obj(std::istream& in, const std::string& name);
Mesh read_ply(std::istream& in, const std::string& name);

// Written atomically (temporary file in the same directory, then rename).
void write_mesh(const std::string& path, const Mesh& mesh);
void write_obj(const std::string& path, const Mesh& mesh);
void write_ply(const std::string& path, const Mesh& mesh);

// Per-vertex scalar maps in PLY (e.g. error maps for `render --scalars`): the binary PLY of
// write_ply with one more vertex property `double NAME` after x, y, z; and the values of
// vertex property `name` of a PLY file (empty name: its first non-list vertex property other
// than x, y, z). InputError when the property is absent or the sizes disagree.
void write_ply_with_scalar(const std::string& path, const Mesh& mesh, const std::string& name,
                           const Eigen::VectorXd& values);
Eigen::VectorXd read_ply_vertex_scalar(const std::string& path, const std::string& name = {});
// One scalar per vertex of a mesh of `vertices` vertices: a .ply as read_ply_vertex_scalar
// (as `compare --errors-ply` writes it), anything else an .npy of shape (n,) or (n, 1).
// InputError naming the file when the count or the shape is wrong.
Eigen::VectorXd read_vertex_scalars(const std::string& path, Eigen::Index vertices);

}  // namespace baresa
