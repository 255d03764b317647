#pragma once
// Closed triangle meshes from implicit surfaces {x : f(x) = 0} (f < 0 inside):
//   marching_tetrahedra  samples f on a regular grid (optionally only in a narrow band) and
//                        polygonises it with baresa::marching_tetrahedra
//                        (marching_tetrahedra.hpp, scan component): a closed 2-manifold with
//                        welded vertices whose faces point to f > 0.
//   decimate             shortest-edge collapses (to the midpoint projected onto f = 0) that
//                        keep the mesh a closed manifold of the same topology (link
//                        condition) and flip no face normal by more than 60 degrees.
//   relax                tangential Laplacian smoothing followed by projection onto f = 0,
//                        and valence-improving edge flips: better-shaped triangles.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <functional>

namespace baresa::synth {

using ScalarField = std::function<double(const Eigen::Vector3d&)>;

// Central-difference gradient (step h).
Eigen::Vector3d field_gradient(const ScalarField& f, const Eigen::Vector3d& x, double h = 1e-5);
// Newton steps x <- x - f(x) grad f / |grad f|^2 (each step clamped to max_step metres).
Eigen::Vector3d project_to_isosurface(const ScalarField& f, Eigen::Vector3d x, int steps = 4,
                                      double max_step = 0.02);

// Grid over the box [lo, hi] with spacing h (padded by one cell; f must be > 0 on the box's
// boundary). `lipschitz` > 0 enables narrow-band evaluation: f is evaluated on a coarse grid
// (stride 4) and fine nodes of coarse cells whose corner values all exceed lipschitz x the
// coarse cell diagonal in magnitude take the sign without evaluation (valid when |grad f| <=
// lipschitz).
Mesh marching_tetrahedra(const ScalarField& f, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         double h, double lipschitz = 0.0);

// Collapses edges until at most target_vertices remain (or no collapse is allowed). The
// merged vertex goes to the edge midpoint, projected onto f = 0 when the edge is longer than
// project_length (shorter ones stay at the midpoint for speed; relax() projects later).
Mesh decimate(const Mesh& mesh, Eigen::Index target_vertices, const ScalarField& f,
              double project_length = 0.0);

// `iterations` rounds of edge flips + tangential smoothing + projection onto f = 0.
void relax(Mesh& mesh, const ScalarField& f, int iterations);

}  // namespace baresa::synth
