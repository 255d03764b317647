#include <algorithm>
#include <array>
#include <baresa/core/error.hpp>
#include <baresa/scan/marching_tetrahedra.hpp>
#include <unordered_map>

namespace baresa {

Eigen::Vector3d IsoGrid::position(std::int64_t id) const {
  const std::int64_t i = id % size.x(), j = (id / size.x()) % size.y(), k = id / (std::int64_t(size.x()) * size.y());
  return origin + spacing * Eigen::Vector3d(double(i), double(j), double(k));
}

namespace {

// The polygonisation of one grid: its vertices (one per crossed edge) and triangles, tetrahedron
// by tetrahedron.
class TetraMarcher {
 public:
  TetraMarcher(const IsoGrid& grid, const std::vector<unsigned char>& inside, const EdgeCrossing& crossing)
      : grid_(grid), inside_(inside), crossing_(crossing), n_(grid.size) {}

  MarchedSurface run() {
    // The six Kuhn tetrahedra: monotone paths 0 -> e_p0 -> e_p0 + e_p1 -> 7 through the cube.
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k + 1 < n_.z(); ++k)
      for (int j = 0; j + 1 < n_.y(); ++j)
        for (int i = 0; i + 1 < n_.x(); ++i) {
          const std::int64_t p = grid_.index(i, j, k);
          int count = 0;
          for (int c = 0; c < 8; ++c) count += inside_[p + step(c)] != 0;
          if (count == 0 || count == 8) continue;
          for (const auto& perm : perms) {
            const int mask[4] = {0, 1 << perm[0], (1 << perm[0]) | (1 << perm[1]), 7};
            tetrahedron(p, mask);
          }
        }
    Mesh& out = result_.mesh;
    out.V.resize(static_cast<Eigen::Index>(verts_.size()), 3);
    for (size_t v = 0; v < verts_.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = verts_[v].transpose();
    out.F.resize(static_cast<Eigen::Index>(tris_.size()), 3);
    for (size_t f = 0; f < tris_.size(); ++f)
      out.F.row(static_cast<Eigen::Index>(f)) << tris_[f][0], tris_[f][1], tris_[f][2];
    return std::move(result_);
  }

 private:
  // Node offset along a cube edge or diagonal: bit 0 = +x, bit 1 = +y, bit 2 = +z.
  std::int64_t step(int dir) const {
    return static_cast<std::int64_t>(dir & 1) + ((dir >> 1) & 1) * static_cast<std::int64_t>(n_.x()) +
           ((dir >> 2) & 1) * static_cast<std::int64_t>(n_.x()) * n_.y();
  }

  // A vertex is keyed by its edge: base node a (the lower end of the monotone Kuhn path) and
  // direction mask, so every tetrahedron using the edge finds the same vertex.
  int vertex_on(std::int64_t p, int from_mask, int to_mask) {
    const std::int64_t a = p + step(from_mask);
    const int dir = to_mask & ~from_mask;  // from_mask is a subset of to_mask
    const std::int64_t key = a * 8 + dir;
    auto it = edge_vertex_.find(key);
    if (it != edge_vertex_.end()) return it->second;
    const std::int64_t b = a + step(dir);
    const double t = crossing_(a, b);
    const Eigen::Vector3d pa = grid_.position(a);
    verts_.push_back(pa + t * (grid_.position(b) - pa));
    result_.vertex_edge.push_back({a, b});
    const int id = static_cast<int>(verts_.size()) - 1;
    edge_vertex_.emplace(key, id);
    return id;
  }

  // The triangles of the tetrahedron of cube p whose corners are p + step(mask[c]): one for a
  // lone corner inside or outside, two (a quad) for two of each.
  void tetrahedron(std::int64_t p, const int (&mask)[4]) {
    bool in[4];
    int n_in = 0;
    for (int c = 0; c < 4; ++c) n_in += (in[c] = inside_[p + step(mask[c])] != 0);
    if (n_in == 0 || n_in == 4) return;
    // The normal must point from the inside corners towards the outside ones.
    Eigen::Vector3d cin = Eigen::Vector3d::Zero(), cout = Eigen::Vector3d::Zero();
    for (int c = 0; c < 4; ++c) (in[c] ? cin : cout) += grid_.position(p + step(mask[c]));
    const Eigen::Vector3d outward = cout / (4 - n_in) - cin / n_in;
    auto edge = [&](int c0, int c1) {
      return c0 < c1 ? vertex_on(p, mask[c0], mask[c1]) : vertex_on(p, mask[c1], mask[c0]);
    };
    auto emit = [&](int a, int b, int c) {
      const Eigen::Vector3d nrm = (verts_[b] - verts_[a]).cross(verts_[c] - verts_[a]);
      if (nrm.dot(outward) < 0) std::swap(b, c);
      tris_.push_back({a, b, c});
    };
    if (n_in == 1 || n_in == 3) {
      int lone = 0;
      for (int c = 0; c < 4; ++c)
        if (in[c] == (n_in == 1)) lone = c;
      int others[3], m = 0;
      for (int c = 0; c < 4; ++c)
        if (c != lone) others[m++] = c;
      emit(edge(lone, others[0]), edge(lone, others[1]), edge(lone, others[2]));
    } else {
      int ins[2], outs[2], a = 0, b = 0;
      for (int c = 0; c < 4; ++c) (in[c] ? ins[a++] : outs[b++]) = c;
      // Quad p-r, p-s, q-s, q-r, split along its shorter diagonal.
      const int pr = edge(ins[0], outs[0]), ps = edge(ins[0], outs[1]);
      const int qs = edge(ins[1], outs[1]), qr = edge(ins[1], outs[0]);
      if ((verts_[pr] - verts_[qs]).squaredNorm() <= (verts_[ps] - verts_[qr]).squaredNorm()) {
        emit(pr, ps, qs);
        emit(pr, qs, qr);
      } else {
        emit(pr, ps, qr);
        emit(ps, qs, qr);
      }
    }
  }

  const IsoGrid& grid_;
  const std::vector<unsigned char>& inside_;
  const EdgeCrossing& crossing_;
  const Eigen::Vector3i n_;
  MarchedSurface result_;
  std::vector<Eigen::Vector3d> verts_;
  std::vector<std::array<int, 3>> tris_;
  std::unordered_map<std::int64_t, int> edge_vertex_;
};

}  // namespace

MarchedSurface marching_tetrahedra(const IsoGrid& grid, const std::vector<unsigned char>& inside,
                                   const EdgeCrossing& crossing) {
  const Eigen::Vector3i n = grid.size;
  if (n.minCoeff() < 2 || static_cast<std::int64_t>(inside.size()) != grid.nodes())
    throw InputError("marching_tetrahedra: " + std::to_string(inside.size()) + " inside flags for a grid of " +
                     std::to_string(n.x()) + "x" + std::to_string(n.y()) + "x" + std::to_string(n.z()) +
                     " nodes (at least 2 per axis)");
  return TetraMarcher(grid, inside, crossing).run();
}

MarchedSurface marching_tetrahedra(const IsoGrid& grid, const std::vector<double>& value, double t_margin) {
  if (static_cast<std::int64_t>(value.size()) != grid.nodes())
    throw InputError("marching_tetrahedra: " + std::to_string(value.size()) + " values for a grid of " +
                     std::to_string(grid.nodes()) + " nodes");
  std::vector<unsigned char> inside(value.size());
  for (size_t p = 0; p < value.size(); ++p) inside[p] = value[p] < 0 ? 1 : 0;
  return marching_tetrahedra(grid, inside, [&](std::int64_t a, std::int64_t b) {
    return std::clamp(value[a] / (value[a] - value[b]), t_margin, 1.0 - t_margin);
  });
}

}  // namespace baresa
