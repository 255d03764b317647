#include <baresa/core/error.hpp>
#include <baresa/synth/self_intersection.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>

namespace baresa::synth {

bool segment_meets_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Möller-Trumbore: p + t (q - p) = a + u (b - a) + v (c - a), t in [0, 1], u, v >= 0, u + v <= 1.
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  const double scale = d.norm() * e1.norm() * e2.norm();
  if (std::abs(det) <= 1e-14 * scale) return false;  // parallel to the plane (coplanar: not detected)
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = inv * e2.dot(qv);
  return t >= 0.0 && t <= 1.0;
}

bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                         const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2) {
  // Two non-coplanar triangles that meet cross along a segment whose ends lie on edges: some
  // edge of one of them meets the other.
  return segment_meets_triangle(a0, a1, b0, b1, b2) || segment_meets_triangle(a1, a2, b0, b1, b2) ||
         segment_meets_triangle(a2, a0, b0, b1, b2) || segment_meets_triangle(b0, b1, a0, a1, a2) ||
         segment_meets_triangle(b1, b2, a0, a1, a2) || segment_meets_triangle(b2, b0, a0, a1, a2);
}

SelfIntersection::SelfIntersection(Faces faces, std::vector<int> vertex_part,
                                   Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> adjacent)
    : faces_(std::move(faces)), vertex_part_(std::move(vertex_part)), adjacent_(std::move(adjacent)) {
  const int P = static_cast<int>(adjacent_.rows());
  if (adjacent_.cols() != P || P < 1 || P > 32) throw InputError("self-intersection: 1..32 parts, square adjacency");
  for (int i = 0; i < P; ++i) adjacent_(i, i) = true;
  part_neighbours_.assign(P, 0u);
  for (int i = 0; i < P; ++i)
    for (int j = 0; j < P; ++j)
      if (adjacent_(i, j) || adjacent_(j, i)) part_neighbours_[i] |= 1u << j;
  face_parts_.assign(static_cast<std::size_t>(faces_.rows()), 0u);
  for (Eigen::Index f = 0; f < faces_.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = faces_(f, k);
      if (v < 0 || v >= static_cast<int>(vertex_part_.size())) throw InputError("self-intersection: face index out of range");
      const int p = vertex_part_[v];
      if (p < 0 || p >= P) throw InputError("self-intersection: vertex part out of range");
      face_parts_[f] |= 1u << p;
    }
}

bool SelfIntersection::counted(Eigen::Index f, Eigen::Index g) const {
  unsigned near = 0;
  for (int p = 0; p < num_parts(); ++p)
    if (face_parts_[f] & (1u << p)) near |= part_neighbours_[p];
  return (face_parts_[g] & near) == 0;
}

namespace {

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  void add(const Eigen::Vector3d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  void add(const Box& b) { lo = lo.cwiseMin(b.lo), hi = hi.cwiseMax(b.hi); }
  bool overlaps(const Box& b) const { return (lo.array() <= b.hi.array()).all() && (b.lo.array() <= hi.array()).all(); }
};

struct Node {
  Box box;
  int left = -1, right = -1;  // children, or -1 for a leaf
  int begin = 0, end = 0;     // leaf range in the order array
};

struct Hierarchy {
  std::vector<Node> nodes;
  std::vector<int> order;
  std::vector<Box> boxes;

  int build(int begin, int end, const std::vector<Eigen::Vector3d>& centre) {
    Node n;
    for (int i = begin; i < end; ++i) n.box.add(boxes[order[i]]);
    n.begin = begin, n.end = end;
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(n);
    if (end - begin > 4) {
      Box cb;
      for (int i = begin; i < end; ++i) cb.add(centre[order[i]]);
      int axis;
      (cb.hi - cb.lo).maxCoeff(&axis);
      const int mid = (begin + end) / 2;
      std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                       [&](int a, int b) { return centre[a][axis] < centre[b][axis]; });
      const int l = build(begin, mid, centre);
      const int r = build(mid, end, centre);
      nodes[id].left = l, nodes[id].right = r;
    }
    return id;
  }
};

}  // namespace

int SelfIntersection::count(const Vertices& V, int limit) const {
  const Eigen::Index F = faces_.rows();
  Hierarchy h;
  h.boxes.resize(static_cast<std::size_t>(F));
  std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(F));
  for (Eigen::Index f = 0; f < F; ++f) {
    for (int k = 0; k < 3; ++k) h.boxes[f].add(V.row(faces_(f, k)).transpose());
    centre[f] = 0.5 * (h.boxes[f].lo + h.boxes[f].hi);
  }
  h.order.resize(static_cast<std::size_t>(F));
  std::iota(h.order.begin(), h.order.end(), 0);
  if (F == 0) return 0;
  h.build(0, static_cast<int>(F), centre);
  int hits = 0;
  std::vector<int> stack;
  for (Eigen::Index f = 0; f < F; ++f) {
    stack.assign(1, 0);
    while (!stack.empty()) {
      const Node& n = h.nodes[stack.back()];
      stack.pop_back();
      if (!n.box.overlaps(h.boxes[f])) continue;
      if (n.left >= 0) {
        stack.push_back(n.left), stack.push_back(n.right);
        continue;
      }
      for (int i = n.begin; i < n.end; ++i) {
        const int g = h.order[i];
        if (g <= f || !h.boxes[g].overlaps(h.boxes[f]) || !counted(f, g)) continue;
        if (triangles_intersect(V.row(faces_(f, 0)).transpose(), V.row(faces_(f, 1)).transpose(),
                                V.row(faces_(f, 2)).transpose(), V.row(faces_(g, 0)).transpose(),
                                V.row(faces_(g, 1)).transpose(), V.row(faces_(g, 2)).transpose()) &&
            ++hits == limit)
          return hits;
      }
    }
  }
  return hits;
}

int SelfIntersection::count_all_pairs(const Vertices& V) const {
  int hits = 0;
  for (Eigen::Index f = 0; f < faces_.rows(); ++f)
    for (Eigen::Index g = f + 1; g < faces_.rows(); ++g)
      if (counted(f, g) &&
          triangles_intersect(V.row(faces_(f, 0)).transpose(), V.row(faces_(f, 1)).transpose(),
                              V.row(faces_(f, 2)).transpose(), V.row(faces_(g, 0)).transpose(),
                              V.row(faces_(g, 1)).transpose(), V.row(faces_(g, 2)).transpose()))
        ++hits;
  return hits;
}

}  // namespace baresa::synth
