#pragma once
// Triangle mesh as a value type: V (nV x 3, metres) and F (nF x 3, 0-based vertex indices,
// counter-clockwise seen from outside).
#include <Eigen/Dense>
#include <string>

namespace baresa {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  Vertices V;
  Faces F;

  Eigen::Index num_vertices() const { return V.rows(); }
  Eigen::Index num_faces() const { return F.rows(); }
};

// Throws InputError("<name>: ...") unless the mesh has at least one face, only finite
// coordinates and only in-range indices. Zero-area faces and non-manifold edges are allowed
// (MeshReport reports them).
void validate(const Mesh& mesh, const std::string& name);

// Same check for vertex positions alone (e.g. a V array from an NPY file).
void validate_vertices(const Vertices& V, const std::string& name);

// Mean length of the mesh's edges, each face's three counted (an edge shared by two faces
// twice): (1 / 3F) Σ_f Σ_k |v_{f,k+1} − v_{f,k}|; 0 for a mesh without faces.
double mean_edge_length(const Mesh& mesh);

}  // namespace baresa
