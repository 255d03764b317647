#include <algorithm>
#include <array>
#include <baresa/core/error.hpp>
#include <baresa/scan/marching_tetrahedra.hpp>
#include <baresa/synth/isosurface.hpp>
#include <cmath>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace baresa::synth {

Eigen::Vector3d field_gradient(const ScalarField& f, const Eigen::Vector3d& x, double h) {
  Eigen::Vector3d g;
  for (int d = 0; d < 3; ++d) {
    Eigen::Vector3d a = x, b = x;
    a[d] += h;
    b[d] -= h;
    g[d] = (f(a) - f(b)) / (2 * h);
  }
  return g;
}

Eigen::Vector3d project_to_isosurface(const ScalarField& f, Eigen::Vector3d x, int steps, double max_step) {
  for (int s = 0; s < steps; ++s) {
    const double v = f(x);
    const Eigen::Vector3d g = field_gradient(f, x);
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12) break;
    Eigen::Vector3d dx = -v * g / g2;
    const double len = dx.norm();
    if (len > max_step) dx *= max_step / len;
    x += dx;
    if (len < 1e-9) break;
  }
  return x;
}

// ---------------------------------------------------------------------------------------
Mesh marching_tetrahedra(const ScalarField& f, const Eigen::Vector3d& lo_in, const Eigen::Vector3d& hi_in,
                         double h, double lipschitz) {
  if (!(h > 0)) throw InputError("marching_tetrahedra: grid spacing must be positive");
  const Eigen::Vector3d lo = lo_in - Eigen::Vector3d::Constant(h);
  const Eigen::Vector3d hi = hi_in + Eigen::Vector3d::Constant(h);
  const long long nx = static_cast<long long>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const long long ny = static_cast<long long>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  const long long nz = static_cast<long long>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  const long long total = nx * ny * nz;
  auto node = [&](long long i, long long j, long long k) { return (k * ny + j) * nx + i; };
  auto pos = [&](long long i, long long j, long long k) {
    return Eigen::Vector3d(lo.x() + i * h, lo.y() + j * h, lo.z() + k * h);
  };
  std::vector<double> val(static_cast<size_t>(total));

  if (lipschitz > 0) {
    const long long S = 4;
    const long long cx = (nx - 1 + S - 1) / S + 1, cy = (ny - 1 + S - 1) / S + 1, cz = (nz - 1 + S - 1) / S + 1;
    std::vector<double> coarse(static_cast<size_t>(cx * cy * cz));
    auto cnode = [&](long long i, long long j, long long k) { return (k * cy + j) * cx + i; };
#pragma omp parallel for schedule(dynamic, 1)
    for (long long k = 0; k < cz; ++k)
      for (long long j = 0; j < cy; ++j)
        for (long long i = 0; i < cx; ++i) coarse[cnode(i, j, k)] = f(pos(i * S, j * S, k * S));
    const double band = lipschitz * std::sqrt(3.0) * S * h;
#pragma omp parallel for schedule(dynamic, 1)
    for (long long k = 0; k < nz; ++k)
      for (long long j = 0; j < ny; ++j)
        for (long long i = 0; i < nx; ++i) {
          const long long ci = std::min(i / S, cx - 2), cj = std::min(j / S, cy - 2), ck = std::min(k / S, cz - 2);
          double mn = 1e300, mx = -1e300;
          for (int b = 0; b < 8; ++b) {
            const double v = coarse[cnode(ci + (b & 1), cj + ((b >> 1) & 1), ck + ((b >> 2) & 1))];
            mn = std::min(mn, v);
            mx = std::max(mx, v);
          }
          double v;
          if (mn > band) v = mn;
          else if (mx < -band) v = mx;
          else v = f(pos(i, j, k));
          val[node(i, j, k)] = v;
        }
  } else {
#pragma omp parallel for schedule(dynamic, 1)
    for (long long k = 0; k < nz; ++k)
      for (long long j = 0; j < ny; ++j)
        for (long long i = 0; i < nx; ++i) val[node(i, j, k)] = f(pos(i, j, k));
  }
  // The box boundary must be outside.
  for (long long k = 0; k < nz; ++k)
    for (long long j = 0; j < ny; ++j)
      for (long long i = 0; i < nx; ++i)
        if ((i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) && val[node(i, j, k)] < 0)
          throw InputError("marching_tetrahedra: the surface reaches the grid's box");
  IsoGrid grid;
  grid.origin = lo;
  grid.spacing = h;
  grid.size = Eigen::Vector3i(static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz));
  // Vertices kept 2 % of an edge away from the nodes (decimation then has no slivers).
  return baresa::marching_tetrahedra(grid, val, 0.02).mesh;
}

// ---------------------------------------------------------------------------------------
namespace {

struct EditableMesh {
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> F;
  std::vector<char> face_dead, vertex_dead;
  std::vector<std::vector<int>> vf;  // faces around each vertex (may hold dead faces)

  explicit EditableMesh(const Mesh& m) {
    V.resize(static_cast<size_t>(m.V.rows()));
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) V[i] = m.V.row(i).transpose();
    F.resize(static_cast<size_t>(m.F.rows()));
    vf.resize(V.size());
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        F[f][c] = m.F(f, c);
        vf[m.F(f, c)].push_back(static_cast<int>(f));
      }
    face_dead.assign(F.size(), 0);
    vertex_dead.assign(V.size(), 0);
  }
  std::vector<int> faces_of(int v) {
    auto& l = vf[v];
    l.erase(std::remove_if(l.begin(), l.end(), [&](int f) { return face_dead[f] != 0; }), l.end());
    return l;
  }
  std::vector<int> neighbours(int v) {
    std::vector<int> n;
    for (int f : faces_of(v))
      for (int c = 0; c < 3; ++c)
        if (F[f][c] != v) n.push_back(F[f][c]);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }
  Eigen::Vector3d normal(const std::array<int, 3>& t) const {
    return (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
  }
  Mesh compact() const {
    std::vector<int> remap(V.size(), -1);
    int nv = 0;
    for (size_t v = 0; v < V.size(); ++v)
      if (!vertex_dead[v]) remap[v] = nv++;
    Mesh m;
    m.V.resize(nv, 3);
    for (size_t v = 0; v < V.size(); ++v)
      if (remap[v] >= 0) m.V.row(remap[v]) = V[v].transpose();
    int nf = 0;
    for (size_t f = 0; f < F.size(); ++f) nf += face_dead[f] ? 0 : 1;
    m.F.resize(nf, 3);
    int k = 0;
    for (size_t f = 0; f < F.size(); ++f)
      if (!face_dead[f]) {
        for (int c = 0; c < 3; ++c) m.F(k, c) = remap[F[f][c]];
        ++k;
      }
    return m;
  }
};

}  // namespace

Mesh decimate(const Mesh& mesh, Eigen::Index target_vertices, const ScalarField& f, double project_length) {
  EditableMesh M(mesh);
  Eigen::Index alive = mesh.V.rows();
  using Entry = std::tuple<double, int, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (const auto& t : M.F)
    for (int c = 0; c < 3; ++c) {
      const int a = t[c], b = t[(c + 1) % 3];
      if (a < b) heap.emplace((M.V[a] - M.V[b]).squaredNorm(), a, b);
    }
  const double cos_limit = 0.5;  // at most 60 degrees of normal change per face
  while (alive > target_vertices && !heap.empty()) {
    const auto [len2, a, b] = heap.top();
    heap.pop();
    if (M.vertex_dead[a] || M.vertex_dead[b]) continue;
    if ((M.V[a] - M.V[b]).squaredNorm() != len2) continue;  // stale entry
    const std::vector<int> fa = M.faces_of(a), fb = M.faces_of(b);
    std::vector<int> shared, opposite;
    for (int fi : fb) {
      const auto& t = M.F[fi];
      if (t[0] == a || t[1] == a || t[2] == a) {
        shared.push_back(fi);
        for (int c = 0; c < 3; ++c)
          if (t[c] != a && t[c] != b) opposite.push_back(t[c]);
      }
    }
    if (shared.size() != 2) continue;  // not an interior manifold edge (or already gone)
    const std::vector<int> na = M.neighbours(a), nb = M.neighbours(b);
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    std::sort(opposite.begin(), opposite.end());
    if (common != opposite) continue;  // link condition
    if (na.size() + nb.size() <= 6) continue;  // would create a degenerate neighbourhood
    const Eigen::Vector3d mid = 0.5 * (M.V[a] + M.V[b]);
    const Eigen::Vector3d p = len2 > project_length * project_length ? project_to_isosurface(f, mid, 3) : mid;
    bool ok = true;
    for (const auto* list : {&fa, &fb}) {
      for (int fi : *list) {
        if (fi == shared[0] || fi == shared[1]) continue;
        std::array<int, 3> t = M.F[fi];
        const Eigen::Vector3d n_old = M.normal(t);
        std::array<Eigen::Vector3d, 3> q;
        for (int c = 0; c < 3; ++c) q[c] = (t[c] == a || t[c] == b) ? p : M.V[t[c]];
        const Eigen::Vector3d n_new = (q[1] - q[0]).cross(q[2] - q[0]);
        const double lo = n_old.norm(), ln = n_new.norm();
        if (ln <= 1e-14) { ok = false; break; }
        if (lo > 1e-14 && n_new.dot(n_old) < cos_limit * lo * ln) { ok = false; break; }
      }
      if (!ok) break;
    }
    if (!ok) continue;
    // Apply: b merges into a at p.
    M.face_dead[shared[0]] = M.face_dead[shared[1]] = 1;
    for (int fi : fb) {
      if (M.face_dead[fi]) continue;
      for (int c = 0; c < 3; ++c)
        if (M.F[fi][c] == b) M.F[fi][c] = a;
      M.vf[a].push_back(fi);
    }
    M.vf[b].clear();
    M.vertex_dead[b] = 1;
    M.V[a] = p;
    --alive;
    for (int n : M.neighbours(a)) heap.emplace((M.V[a] - M.V[n]).squaredNorm(), std::min(a, n), std::max(a, n));
  }
  return M.compact();
}

void relax(Mesh& mesh, const ScalarField& f, int iterations) {
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  auto edge_key = [nv](long long a, long long b) { return std::min(a, b) * nv + std::max(a, b); };
  for (int it = 0; it < iterations; ++it) {
    // 1. Edge flips towards valence 6 on nearly flat edges.
    std::vector<int> valence(static_cast<size_t>(nv), 0);
    std::unordered_map<long long, std::array<int, 2>> edge_faces;
    edge_faces.reserve(static_cast<size_t>(3 * nf));
    for (Eigen::Index fi = 0; fi < nf; ++fi)
      for (int c = 0; c < 3; ++c) {
        const int a = mesh.F(fi, c), b = mesh.F(fi, (c + 1) % 3);
        auto [pos, fresh] = edge_faces.try_emplace(edge_key(a, b), std::array<int, 2>{-1, -1});
        if (fresh) ++valence[a], ++valence[b];
        (a < b ? pos->second[0] : pos->second[1]) = static_cast<int>(fi);
      }
    std::vector<char> touched(static_cast<size_t>(nf), 0);
    std::vector<long long> keys;
    keys.reserve(edge_faces.size());
    for (const auto& e : edge_faces) keys.push_back(e.first);
    std::sort(keys.begin(), keys.end());  // deterministic order
    auto third = [&](int fi, int a, int b) {
      for (int c = 0; c < 3; ++c)
        if (mesh.F(fi, c) != a && mesh.F(fi, c) != b) return mesh.F(fi, c);
      return -1;
    };
    auto nrm = [&](int x, int y, int z) {
      return Eigen::Vector3d((mesh.V.row(y) - mesh.V.row(x)).cross(mesh.V.row(z) - mesh.V.row(x)).transpose());
    };
    for (long long key : keys) {
      const auto faces = edge_faces[key];
      if (faces[0] < 0 || faces[1] < 0 || touched[faces[0]] || touched[faces[1]]) continue;
      const int lo_v = static_cast<int>(key / nv), hi_v = static_cast<int>(key % nv);
      // f1 holds the directed edge a->b.
      int f1 = faces[0], f2 = faces[1], a = lo_v, b = hi_v;
      const int c = third(f1, a, b), d = third(f2, a, b);
      if (c == d || edge_faces.count(edge_key(c, d))) continue;
      if (valence[a] <= 4 || valence[b] <= 4) continue;
      auto dev = [](int v) { return (v - 6) * (v - 6); };
      const int before = dev(valence[a]) + dev(valence[b]) + dev(valence[c]) + dev(valence[d]);
      const int after = dev(valence[a] - 1) + dev(valence[b] - 1) + dev(valence[c] + 1) + dev(valence[d] + 1);
      if (after >= before) continue;
      const Eigen::Vector3d n1 = nrm(a, b, c), n2 = nrm(b, a, d);
      if (n1.dot(n2) < 0.95 * n1.norm() * n2.norm()) continue;  // keep creases
      const Eigen::Vector3d m1 = nrm(a, d, c), m2 = nrm(d, b, c);
      const Eigen::Vector3d navg = n1 + n2;
      if (m1.dot(navg) <= 0.5 * m1.norm() * navg.norm() || m2.dot(navg) <= 0.5 * m2.norm() * navg.norm()) continue;
      mesh.F.row(f1) << a, d, c;
      mesh.F.row(f2) << d, b, c;
      touched[f1] = touched[f2] = 1;
      --valence[a], --valence[b], ++valence[c], ++valence[d];
      edge_faces.erase(key);
      edge_faces[edge_key(c, d)] = {f1, f2};
    }
    // 2. Tangential smoothing, then back onto the surface.
    std::vector<Eigen::Vector3d> sum(static_cast<size_t>(nv), Eigen::Vector3d::Zero()), normal = sum;
    std::vector<int> count(static_cast<size_t>(nv), 0);
    for (Eigen::Index fi = 0; fi < nf; ++fi) {
      const int i0 = mesh.F(fi, 0), i1 = mesh.F(fi, 1), i2 = mesh.F(fi, 2);
      const Eigen::Vector3d n = nrm(i0, i1, i2);
      for (int c = 0; c < 3; ++c) {
        const int v = mesh.F(fi, c), w = mesh.F(fi, (c + 1) % 3);
        sum[v] += mesh.V.row(w).transpose();  // each directed edge once: every neighbour once
        ++count[v];
        normal[v] += n;
      }
    }
    Vertices next = mesh.V;
#pragma omp parallel for schedule(static)
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (count[v] == 0) continue;
      const Eigen::Vector3d x = mesh.V.row(v).transpose();
      const Eigen::Vector3d n = normal[v].normalized();
      Eigen::Vector3d d = sum[v] / count[v] - x;
      d -= n * n.dot(d);
      next.row(v) = project_to_isosurface(f, x + 0.5 * d, 2).transpose();
    }
    mesh.V = next;
  }
}

}  // namespace baresa::synth
