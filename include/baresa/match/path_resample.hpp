#pragma once
// Time refinement of a discrete path: linear resampling. Point j of the new path sits at
// t_j = j / (M-1) on the piecewise-linear interpolation of the old points at t_i = i / (N-1),
// so the end points are kept exactly and a straight path stays straight (N = 2 -> 3 -> 5
// inserts the midpoints). Works on codes (linear in the latent space too, since q = q̄ + Bα
// is affine) and on vertex arrays.
#include <baresa/core/mesh.hpp>
#include <baresa/match/path_problem.hpp>
#include <vector>

namespace baresa {

// Throws InputError if path.size() < 2 or points < 2.
PathCodes resample_path(const PathCodes& path, int points);
std::vector<Vertices> resample_path(const std::vector<Vertices>& path, int points);

// The straight path from a to b with points points (points >= 2).
std::vector<Vertices> straight_path(const Vertices& a, const Vertices& b, int points);

}  // namespace baresa
