#pragma once
// Topological clean-up used after removing faces from a mesh (scan holes, partial views).
// Every function returns the kept faces/vertices as index maps so per-vertex data can follow.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa {

// Keeps the faces with keep[f] true. Returns the new mesh with unreferenced vertices removed;
// vertex_map (if given) receives, for each new vertex, its index in the input.
Mesh keep_faces(const Mesh& mesh, const std::vector<bool>& keep,
                std::vector<int>* vertex_map = nullptr);

// Removes unreferenced vertices (vertex_map as above).
Mesh remove_unreferenced_vertices(const Mesh& mesh, std::vector<int>* vertex_map = nullptr);

// Connected components of the faces (faces sharing a vertex are connected): one label per
// face, labels 0..count-1 in order of first appearance. Returns count.
int face_components(const Mesh& mesh, std::vector<int>& label);

// Faces to keep so that no vertex is non-manifold: where the faces around a vertex form
// several fans (edge-connected groups), only the largest fan stays. Repeats until stable.
// Edge-manifold input is assumed (each edge has at most two faces).
std::vector<bool> manifold_vertex_faces(const Mesh& mesh);

// Number of boundary loops (connected components of the boundary edges).
int boundary_loops(const Mesh& mesh);

}  // namespace baresa
