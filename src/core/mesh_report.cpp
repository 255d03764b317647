#include <algorithm>
#include <baresa/core/mesh_report.hpp>
#include <map>
#include <numeric>
#include <vector>

namespace baresa {

Eigen::VectorXd face_areas(const Mesh& mesh) {
  Eigen::VectorXd a(mesh.F.rows());
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.V.row(mesh.F(f, 1))) - p0;
    const Eigen::Vector3d e2 = Eigen::Vector3d(mesh.V.row(mesh.F(f, 2))) - p0;
    a[f] = 0.5 * e1.cross(e2).norm();
  }
  return a;
}

namespace {
int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}
}  // namespace

MeshReport report(const Mesh& mesh) {
  MeshReport r;
  r.vertices = mesh.V.rows();
  r.faces = mesh.F.rows();
  if (r.vertices > 0) {
    r.bbox_min = mesh.V.colwise().minCoeff().transpose();
    r.bbox_max = mesh.V.colwise().maxCoeff().transpose();
  }
  const Eigen::VectorXd areas = face_areas(mesh);
  r.area = areas.sum();
  const double diag2 = (r.bbox_max - r.bbox_min).squaredNorm();
  for (Eigen::Index f = 0; f < r.faces; ++f)
    if (areas[f] <= 1e-12 * diag2) ++r.zero_area_faces;

  // Undirected edges with their face counts.
  std::vector<std::pair<long long, int>> edges;
  edges.reserve(static_cast<size_t>(3 * r.faces));
  const long long n = r.vertices;
  for (Eigen::Index f = 0; f < r.faces; ++f)
    for (int k = 0; k < 3; ++k) {
      long long a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      edges.emplace_back(a * n + b, 1);
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    const size_t count = j - i;
    ++r.edges;
    if (count == 1) ++r.boundary_edges;
    if (count >= 3) ++r.non_manifold_edges;
    i = j;
  }

  // Components over faces that share a vertex; unreferenced vertices are not components.
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(static_cast<size_t>(n), 0);
  for (Eigen::Index f = 0; f < r.faces; ++f) {
    for (int k = 0; k < 3; ++k) used[mesh.F(f, k)] = 1;
    const int a = find_root(parent, mesh.F(f, 0));
    for (int k = 1; k < 3; ++k) {
      const int b = find_root(parent, mesh.F(f, k));
      if (a != b) parent[b] = a;
    }
  }
  Eigen::Index referenced = 0;
  for (long long i = 0; i < n; ++i) {
    if (!used[i]) {
      ++r.unreferenced_vertices;
      continue;
    }
    ++referenced;
    if (find_root(parent, static_cast<int>(i)) == i) ++r.components;
  }
  r.euler_characteristic = referenced - r.edges + r.faces;

  // Signed volume: sum over faces of p0 . (p1 x p2) / 6.
  double vol = 0.0;
  for (Eigen::Index f = 0; f < r.faces; ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2));
    vol += p0.dot(p1.cross(p2)) / 6.0;
  }
  r.signed_volume = vol;
  return r;
}

}  // namespace baresa
