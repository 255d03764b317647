#include <algorithm>
#include <baresa/core/error.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <limits>

namespace baresa {

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& bary) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = {1, 0, 0};
    return a;
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = {0, 1, 0};
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    bary = {1 - v, v, 0};
    return a + v * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = {0, 0, 1};
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    bary = {1 - w, 0, w};
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = {0, 1 - w, w};
    return b + w * (c - b);
  }
  const double denom = va + vb + vc;
  if (!(denom > 0)) {  // degenerate (zero-area) triangle: nearest of its vertices
    const double da = (p - a).squaredNorm(), db = (p - b).squaredNorm(), dc = (p - c).squaredNorm();
    if (da <= db && da <= dc) {
      bary = {1, 0, 0};
      return a;
    }
    if (db <= dc) {
      bary = {0, 1, 0};
      return b;
    }
    bary = {0, 0, 1};
    return c;
  }
  const double v = vb / denom, w = vc / denom;
  bary = {1 - v - w, v, w};
  return a + ab * v + ac * w;
}

SurfaceBVH::SurfaceBVH(const Mesh& mesh) : mesh_(mesh) {
  if (mesh_.F.rows() == 0) throw InputError("SurfaceBVH: mesh has no faces");
  std::vector<Eigen::Vector3d> centroids(mesh_.F.rows());
  for (Eigen::Index f = 0; f < mesh_.F.rows(); ++f)
    centroids[f] = (mesh_.V.row(mesh_.F(f, 0)) + mesh_.V.row(mesh_.F(f, 1)) +
                    mesh_.V.row(mesh_.F(f, 2))).transpose() / 3.0;
  order_.resize(mesh_.F.rows());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  nodes_.reserve(2 * order_.size() / 2 + 8);
  build(0, static_cast<int>(order_.size()), centroids);
}

int SurfaceBVH::build(int begin, int end, const std::vector<Eigen::Vector3d>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo, clo = lo, chi = -lo;
  for (int i = begin; i < end; ++i) {
    const int f = order_[i];
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d v = mesh_.V.row(mesh_.F(f, j)).transpose();
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    clo = clo.cwiseMin(centroids[f]);
    chi = chi.cwiseMax(centroids[f]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= 4) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     if (centroids[a][axis] != centroids[b][axis])
                       return centroids[a][axis] < centroids[b][axis];
                     return a < b;
                   });
  const int l = build(begin, mid, centroids);
  const int r = build(mid, end, centroids);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

namespace {
double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}
}  // namespace

ClosestPoint SurfaceBVH::closest(const Eigen::Vector3d& p) const {
  ClosestPoint best;
  best.distance2 = std::numeric_limits<double>::infinity();
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_distance2(p, n.lo, n.hi) > best.distance2) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = order_[i];
        Eigen::Vector3d bary;
        const Eigen::Vector3d q = closest_point_on_triangle(
            p, mesh_.V.row(mesh_.F(f, 0)).transpose(), mesh_.V.row(mesh_.F(f, 1)).transpose(),
            mesh_.V.row(mesh_.F(f, 2)).transpose(), bary);
        const double d2 = (q - p).squaredNorm();
        // Ties go to the lower face index so the answer does not depend on the traversal.
        if (d2 < best.distance2 || (d2 == best.distance2 && f < best.face)) {
          best.distance2 = d2;
          best.face = f;
          best.point = q;
          best.barycentric = bary;
        }
      }
      continue;
    }
    const double dl = box_distance2(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_distance2(p, nodes_[n.right].lo, nodes_[n.right].hi);
    // Push the farther child first so the nearer one is searched first.
    if (dl <= dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return best;
}

}  // namespace baresa
