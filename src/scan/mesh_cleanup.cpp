#include <algorithm>
#include <baresa/scan/mesh_cleanup.hpp>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace baresa {

Mesh remove_unreferenced_vertices(const Mesh& mesh, std::vector<int>* vertex_map) {
  std::vector<int> new_index(mesh.V.rows(), -1);
  std::vector<int> old_index;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int j = 0; j < 3; ++j) {
      int& n = new_index[mesh.F(f, j)];
      if (n < 0) {
        n = static_cast<int>(old_index.size());
        old_index.push_back(mesh.F(f, j));
      }
    }
  // Keep the input's vertex order among the kept vertices.
  std::vector<int> sorted = old_index;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) new_index[sorted[i]] = static_cast<int>(i);
  Mesh out;
  out.V.resize(static_cast<Eigen::Index>(sorted.size()), 3);
  for (size_t i = 0; i < sorted.size(); ++i) out.V.row(i) = mesh.V.row(sorted[i]);
  out.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int j = 0; j < 3; ++j) out.F(f, j) = new_index[mesh.F(f, j)];
  if (vertex_map) *vertex_map = sorted;
  return out;
}

Mesh keep_faces(const Mesh& mesh, const std::vector<bool>& keep, std::vector<int>* vertex_map) {
  Mesh kept;
  kept.V = mesh.V;
  const Eigen::Index n = std::count(keep.begin(), keep.end(), true);
  kept.F.resize(n, 3);
  Eigen::Index k = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (keep[f]) kept.F.row(k++) = mesh.F.row(f);
  return remove_unreferenced_vertices(kept, vertex_map);
}

namespace {
int find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}
void unite(std::vector<int>& parent, int a, int b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}
std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
}  // namespace

int face_components(const Mesh& mesh, std::vector<int>& label) {
  std::vector<int> parent(mesh.V.rows());
  std::iota(parent.begin(), parent.end(), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    unite(parent, mesh.F(f, 0), mesh.F(f, 1));
    unite(parent, mesh.F(f, 0), mesh.F(f, 2));
  }
  label.assign(mesh.F.rows(), -1);
  std::unordered_map<int, int> ids;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int root = find(parent, mesh.F(f, 0));
    auto it = ids.find(root);
    if (it == ids.end()) it = ids.emplace(root, static_cast<int>(ids.size())).first;
    label[f] = it->second;
  }
  return static_cast<int>(ids.size());
}

std::vector<bool> manifold_vertex_faces(const Mesh& mesh) {
  std::vector<bool> keep(mesh.F.rows(), true);
  for (int pass = 0; pass < 10; ++pass) {
    // Faces around each vertex.
    std::vector<std::vector<int>> around(mesh.V.rows());
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      if (keep[f])
        for (int j = 0; j < 3; ++j) around[mesh.F(f, j)].push_back(static_cast<int>(f));
    bool changed = false;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      const auto& fs = around[v];
      if (fs.size() < 2) continue;
      // Fans: faces around v joined when they share an edge through v.
      std::vector<int> parent(fs.size());
      std::iota(parent.begin(), parent.end(), 0);
      std::unordered_map<int, int> by_other;  // other endpoint of an edge through v -> face slot
      for (size_t s = 0; s < fs.size(); ++s)
        for (int j = 0; j < 3; ++j) {
          const int w = mesh.F(fs[s], j);
          if (w == v) continue;
          auto it = by_other.find(w);
          if (it == by_other.end())
            by_other.emplace(w, static_cast<int>(s));
          else
            unite(parent, static_cast<int>(s), it->second);
        }
      std::unordered_map<int, int> size;
      for (size_t s = 0; s < fs.size(); ++s) ++size[find(parent, static_cast<int>(s))];
      if (size.size() < 2) continue;
      // Largest fan wins; ties go to the fan with the lowest face index (the lowest root).
      int best = -1, best_size = -1;
      for (size_t s = 0; s < fs.size(); ++s) {
        const int r = find(parent, static_cast<int>(s));
        if (size[r] > best_size || (size[r] == best_size && r < best)) best = r, best_size = size[r];
      }
      for (size_t s = 0; s < fs.size(); ++s)
        if (find(parent, static_cast<int>(s)) != best) keep[fs[s]] = false, changed = true;
    }
    if (!changed) break;
  }
  return keep;
}

int boundary_loops(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, int> count;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int j = 0; j < 3; ++j) ++count[edge_key(mesh.F(f, j), mesh.F(f, (j + 1) % 3))];
  std::vector<int> parent(mesh.V.rows());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> on_boundary(mesh.V.rows(), false);
  for (const auto& [key, c] : count)
    if (c == 1) {
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xFFFFFFFFu);
      unite(parent, a, b);
      on_boundary[a] = on_boundary[b] = true;
    }
  int loops = 0;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (on_boundary[v] && find(parent, static_cast<int>(v)) == v) ++loops;
  return loops;
}

}  // namespace baresa
