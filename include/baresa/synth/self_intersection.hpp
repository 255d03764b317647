#pragma once
// Self-intersection of a posed body mesh between body parts that cannot touch through a joint:
// every triangle carries the body parts of its vertices, and a pair of triangles counts when
// they intersect and no part of one is the same as, or adjacent (through one joint) to, a part
// of the other. Contacts across one joint (a calf pressed on the thigh in a deep squat, an
// upper arm on the chest) are what linear blend skinning makes of real soft-tissue contact and
// are not counted; a hand inside the chest, crossed thighs or a forearm through the head are.
//
// Triangle test: two triangles intersect iff an edge of one crosses the other (closed
// triangles; segment/triangle by Möller-Trumbore with t in [0, 1]). Coplanar overlapping pairs
// are not detected (they do not occur between distinct body parts in general position).
// Candidate pairs come from a bounding-volume hierarchy of axis-aligned boxes over the
// triangles (median split on the longest axis, leaves of at most 4 triangles).
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa::synth {

// Closed triangles (a0, a1, a2) and (b0, b1, b2) share a point (non-coplanar case).
bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                         const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

// The closed segment p -> q meets the closed triangle (a, b, c).
bool segment_meets_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c);

class SelfIntersection {
 public:
  // faces: the mesh connectivity; vertex_part: a body part index (0..P-1) per vertex;
  // adjacent: P x P, true where two parts meet at a joint (the diagonal is implied).
  SelfIntersection(Faces faces, std::vector<int> vertex_part,
                   Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> adjacent);

  // Number of intersecting counted pairs (stops counting at `limit` when limit > 0).
  int count(const Vertices& V, int limit = 0) const;
  // The same by testing every counted pair (no hierarchy): the reference of the tests.
  int count_all_pairs(const Vertices& V) const;

  int num_parts() const { return static_cast<int>(adjacent_.rows()); }
  // True when triangles f and g are a counted pair (parts neither equal nor adjacent).
  bool counted(Eigen::Index f, Eigen::Index g) const;

 private:
  Faces faces_;
  std::vector<int> vertex_part_;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> adjacent_;  // with the diagonal set
  std::vector<unsigned> face_parts_;                                // bit set of parts per face
  std::vector<unsigned> part_neighbours_;                           // bit set: parts equal or adjacent
};

}  // namespace baresa::synth
