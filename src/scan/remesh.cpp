#include <algorithm>
#include <array>
#include <baresa/core/error.hpp>
#include <baresa/scan/marching_tetrahedra.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace baresa {

namespace {

// Sign of the canonical 2-D orientation of p against the edge between vertices i and j of
// the projected triangle, oriented i -> j. The value is computed from the lower-indexed
// vertex so the two faces sharing an edge see exactly opposite values; an exact zero is
// resolved by perturbing p by (eps, eps^2) (simulation of simplicity), the same way for
// both faces, so a ray through an edge or vertex is counted exactly once.
struct Orient {
  double value;  // signed doubled area for i -> j
  int sign;      // -1, 0 (degenerate edge), +1 after perturbation
};

Orient orient(int i, int j, const Eigen::Vector2d& Pi, const Eigen::Vector2d& Pj,
              const Eigen::Vector2d& p) {
  const bool flip = i > j;
  const Eigen::Vector2d& a = flip ? Pj : Pi;
  const Eigen::Vector2d& b = flip ? Pi : Pj;
  const Eigen::Vector2d d = b - a;
  const double e = d.x() * (p.y() - a.y()) - d.y() * (p.x() - a.x());
  int s;
  if (e > 0)
    s = 1;
  else if (e < 0)
    s = -1;
  else if (d.y() != 0)
    s = d.y() < 0 ? 1 : -1;  // e(p + delta) = -d.y eps + d.x eps^2
  else
    s = d.x() > 0 ? 1 : (d.x() < 0 ? -1 : 0);
  return flip ? Orient{-e, -s} : Orient{e, s};
}

struct Crossing {
  std::int64_t column;
  double t;  // coordinate along the ray axis
  int sign;  // +1 where the surface normal points along +axis (the ray leaves), -1 enters
  bool operator<(const Crossing& o) const {
    if (column != o.column) return column < o.column;
    if (t != o.t) return t < o.t;
    return sign < o.sign;
  }
};

}  // namespace

std::vector<unsigned char> inside_grid(const Mesh& surface, const Eigen::Vector3d& origin,
                                       double h, const Eigen::Vector3i& n) {
  const std::int64_t total = static_cast<std::int64_t>(n.x()) * n.y() * n.z();
  std::vector<unsigned char> votes(total, 0);
  auto index = [&](const std::array<int, 3>& c) {
    return c[0] + static_cast<std::int64_t>(n.x()) * (c[1] + static_cast<std::int64_t>(n.y()) * c[2]);
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) is right-handed
    std::vector<Crossing> crossings;
    for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
      const int ids[3] = {surface.F(f, 0), surface.F(f, 1), surface.F(f, 2)};
      Eigen::Vector2d P[3];
      double depth[3];
      double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
      for (int k = 0; k < 3; ++k) {
        P[k] = Eigen::Vector2d(surface.V(ids[k], u), surface.V(ids[k], v));
        depth[k] = surface.V(ids[k], axis);
        umin = std::min(umin, P[k].x());
        umax = std::max(umax, P[k].x());
        vmin = std::min(vmin, P[k].y());
        vmax = std::max(vmax, P[k].y());
      }
      const int iu0 = std::max(0, static_cast<int>(std::ceil((umin - origin[u]) / h)));
      const int iu1 = std::min(n[u] - 1, static_cast<int>(std::floor((umax - origin[u]) / h)));
      const int iv0 = std::max(0, static_cast<int>(std::ceil((vmin - origin[v]) / h)));
      const int iv1 = std::min(n[v] - 1, static_cast<int>(std::floor((vmax - origin[v]) / h)));
      for (int iv = iv0; iv <= iv1; ++iv)
        for (int iu = iu0; iu <= iu1; ++iu) {
          const Eigen::Vector2d p(origin[u] + iu * h, origin[v] + iv * h);
          const Orient ea = orient(ids[1], ids[2], P[1], P[2], p);  // opposite vertex 0
          const Orient eb = orient(ids[2], ids[0], P[2], P[0], p);  // opposite vertex 1
          const Orient ec = orient(ids[0], ids[1], P[0], P[1], p);  // opposite vertex 2
          if (ea.sign == 0 || ea.sign != eb.sign || eb.sign != ec.sign) continue;
          const double sum = ea.value + eb.value + ec.value;
          double t;
          if (sum != 0)
            t = (ea.value * depth[0] + eb.value * depth[1] + ec.value * depth[2]) / sum;
          else
            t = (depth[0] + depth[1] + depth[2]) / 3;
          crossings.push_back({iu + static_cast<std::int64_t>(n[u]) * iv, t, ea.sign});
        }
    }
    std::sort(crossings.begin(), crossings.end());
    // Sweep each column from the far end: the winding number of a grid point is the sum of
    // the signs of the crossings beyond it along +axis.
    size_t c = 0;
    while (c < crossings.size()) {
      size_t e = c;
      while (e < crossings.size() && crossings[e].column == crossings[c].column) ++e;
      const int iu = static_cast<int>(crossings[c].column % n[u]);
      const int iv = static_cast<int>(crossings[c].column / n[u]);
      int winding = 0;
      size_t next = e;  // crossings [next, e) are beyond the current point
      for (int k = n[axis] - 1; k >= 0; --k) {
        const double x = origin[axis] + k * h;
        while (next > c && crossings[next - 1].t > x) winding += crossings[--next].sign;
        if (winding >= 1) {
          std::array<int, 3> g;
          g[axis] = k;
          g[u] = iu;
          g[v] = iv;
          ++votes[index(g)];
        }
      }
      c = e;
    }
  }
  for (auto& vote : votes) vote = vote >= 2 ? 1 : 0;
  return votes;
}

namespace {

// The grid's points as flags (index i + nx (j + ny k)), with points beyond the grid outside.
struct GridFlags {
  std::int64_t nx, ny, nz, total;
  explicit GridFlags(const Eigen::Vector3i& n) : nx(n.x()), ny(n.y()), nz(n.z()), total(nx * ny * nz) {}
  std::int64_t id(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + nx * (j + ny * k); }
  bool in_grid(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return !(i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz);
  }
  bool is_out(const std::vector<unsigned char>& set, std::int64_t i, std::int64_t j, std::int64_t k) const {
    if (!in_grid(i, j, k)) return true;  // beyond: outside
    return set[id(i, j, k)] != 0;
  }
};

// Erosion by the 3x3x3 cube, `radius` times: points whose whole neighbourhood is outside.
std::vector<unsigned char> eroded(std::vector<unsigned char> core, const GridFlags& g, int radius) {
  for (int r = 0; r < radius; ++r) {
    std::vector<unsigned char> next(g.total, 0);
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < g.nz; ++k)
      for (std::int64_t j = 0; j < g.ny; ++j)
        for (std::int64_t i = 0; i < g.nx; ++i) {
          if (!core[g.id(i, j, k)]) continue;
          bool all = true;
          for (int dk = -1; dk <= 1 && all; ++dk)
            for (int dj = -1; dj <= 1 && all; ++dj)
              for (int di = -1; di <= 1 && all; ++di) all = g.is_out(core, i + di, j + dj, k + dk);
          next[g.id(i, j, k)] = all ? 1 : 0;
        }
    core.swap(next);
  }
  return core;
}

// The part of `core` connected (6-neighbourhood) to the grid's border.
std::vector<unsigned char> reached_from_border(const std::vector<unsigned char>& core, const GridFlags& g) {
  const std::int64_t nx = g.nx, ny = g.ny, nz = g.nz;
  std::vector<unsigned char> reach(g.total, 0);
  std::vector<std::int64_t> queue;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
        if ((i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) && core[g.id(i, j, k)]) {
          reach[g.id(i, j, k)] = 1;
          queue.push_back(g.id(i, j, k));
        }
  for (size_t q = 0; q < queue.size(); ++q) {
    const std::int64_t p = queue[q];
    const std::int64_t i = p % nx, j = (p / nx) % ny, k = p / (nx * ny);
    const std::int64_t nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                   {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    for (const auto& c : nb) {
      if (!g.in_grid(c[0], c[1], c[2])) continue;
      const std::int64_t id = g.id(c[0], c[1], c[2]);
      if (core[id] && !reach[id]) {
        reach[id] = 1;
        queue.push_back(id);
      }
    }
  }
  return reach;
}

// Dilation of `reach` by the same cube, `radius` times, within `out`.
std::vector<unsigned char> dilated_within(std::vector<unsigned char> reach, const std::vector<unsigned char>& out,
                                          const GridFlags& g, int radius) {
  for (int r = 0; r < radius; ++r) {
    std::vector<unsigned char> next = reach;
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < g.nz; ++k)
      for (std::int64_t j = 0; j < g.ny; ++j)
        for (std::int64_t i = 0; i < g.nx; ++i) {
          const std::int64_t p = g.id(i, j, k);
          if (reach[p] || !out[p]) continue;
          bool any = false;
          for (int dk = -1; dk <= 1 && !any; ++dk)
            for (int dj = -1; dj <= 1 && !any; ++dj)
              for (int di = -1; di <= 1 && !any; ++di) {
                const std::int64_t a = i + di, b = j + dj, c = k + dk;
                if (!g.in_grid(a, b, c)) continue;
                any = reach[g.id(a, b, c)] != 0;
              }
          next[p] = any ? 1 : 0;
        }
    reach.swap(next);
  }
  return reach;
}

// Sealed pockets of fewer than `min_points` grid points (shallow dimples that the coarse
// cube misjudges) stay outside. Components by the 26-neighbourhood, in index order.
void drop_small_pockets(std::vector<unsigned char>& sealed, const GridFlags& g, int min_points) {
  const std::int64_t nx = g.nx, ny = g.ny;
  std::vector<unsigned char> done(g.total, 0);
  std::vector<std::int64_t> comp;
  for (std::int64_t start = 0; start < g.total; ++start) {
    if (!sealed[start] || done[start]) continue;
    comp.clear();
    comp.push_back(start);
    done[start] = 1;
    for (size_t q = 0; q < comp.size(); ++q) {
      const std::int64_t p = comp[q];
      const std::int64_t i = p % nx, j = (p / nx) % ny, k = p / (nx * ny);
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const std::int64_t a = i + di, b = j + dj, c = k + dk;
            if (!g.in_grid(a, b, c)) continue;
            const std::int64_t id = g.id(a, b, c);
            if (sealed[id] && !done[id]) {
              done[id] = 1;
              comp.push_back(id);
            }
          }
    }
    if (static_cast<int>(comp.size()) < min_points)
      for (std::int64_t p : comp) sealed[p] = 0;
  }
}

}  // namespace

std::vector<unsigned char> sealed_outside(const std::vector<unsigned char>& inside,
                                          const Eigen::Vector3i& n, int radius, int min_points) {
  const GridFlags g(n);
  std::vector<unsigned char> out(g.total);
  for (std::int64_t p = 0; p < g.total; ++p) out[p] = inside[p] ? 0 : 1;
  const std::vector<unsigned char> core = eroded(out, g, radius);
  const std::vector<unsigned char> reach = dilated_within(reached_from_border(core, g), out, g, radius);
  std::vector<unsigned char> sealed(g.total, 0);
  for (std::int64_t p = 0; p < g.total; ++p) sealed[p] = (out[p] && !reach[p]) ? 1 : 0;
  drop_small_pockets(sealed, g, min_points);
  return sealed;
}

namespace {

using RowMatrix3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

Eigen::Vector3d face_normal(const RowMatrix3& V, const Faces& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a);
}

// Moves vertices towards `target`, but no face may flip or collapse relative to its state
// at `current`: the vertices of a face that would are moved only half as far (repeatedly,
// down to not at all). Returns the new positions.
RowMatrix3 guarded_move(const RowMatrix3& current, const RowMatrix3& target, const Faces& F) {
  std::vector<double> alpha(current.rows(), 1.0);
  RowMatrix3 next = target;
  std::vector<Eigen::Vector3d> before(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) before[f] = face_normal(current, F, f);
  for (int round = 0; round < 60; ++round) {
    bool any = false;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d after = face_normal(next, F, f);
      const double nb = before[f].norm(), na = after.norm();
      // Bad: normal turned by more than 60 degrees, or area shrank below 1 % of before.
      if (after.dot(before[f]) > 0.5 * na * nb && na > 0.01 * nb) continue;
      for (int j = 0; j < 3; ++j) {
        const int v = F(f, j);
        if (alpha[v] == 0.0) continue;
        alpha[v] = alpha[v] > 0.2 ? 0.5 * alpha[v] : 0.0;
        next.row(v) = current.row(v) + alpha[v] * (target.row(v) - current.row(v));
        any = true;
      }
    }
    if (!any) break;
  }
  return next;
}

// The sampling grid of remesh_isosurface (also the one polygonised): empty layers around the
// surface; the fractional shift keeps grid points off the coordinates of axis-aligned input
// (exact hits are handled anyway, but rarer is cheaper).
IsoGrid remesh_grid(const Mesh& surface, const RemeshOptions& opts) {
  const double h = opts.voxel;
  const Eigen::Vector3d lo = surface.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = surface.V.colwise().maxCoeff().transpose();
  const double pad = 2.0 + opts.close_radius;  // empty layers (the closing needs room)
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant((pad + 0.3819660112501051) * h);
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi[a] + pad * h - origin[a]) / h);
    if (cells > 1e6) throw InputError("remesh_isosurface: voxel is too small for the mesh");
    n[a] = static_cast<int>(cells) + 1;
  }
  const long long total = static_cast<long long>(n.x()) * n.y() * n.z();
  if (total > opts.max_grid_points)
    throw InputError("remesh_isosurface: a voxel of " + std::to_string(h) + " m needs " +
                     std::to_string(total) + " grid points (limit " +
                     std::to_string(opts.max_grid_points) + ")");
  IsoGrid grid;
  grid.origin = origin;
  grid.spacing = h;
  grid.size = n;
  return grid;
}

// The grid points at the ends of every edge of the Kuhn tetrahedra that changes sign, in
// index order.
std::vector<std::int64_t> sign_change_points(const IsoGrid& grid, const std::vector<unsigned char>& inside) {
  const Eigen::Vector3i& n = grid.size;
  const std::int64_t total = static_cast<std::int64_t>(n.x()) * n.y() * n.z();
  // The 7 edge directions of the Kuhn tetrahedra (bit 0 = +x, bit 1 = +y, bit 2 = +z).
  auto step = [&](int dir) {
    return static_cast<std::int64_t>(dir & 1) + ((dir >> 1) & 1) * static_cast<std::int64_t>(n.x()) +
           ((dir >> 2) & 1) * static_cast<std::int64_t>(n.x()) * n.y();
  };
  std::vector<unsigned char> needed(total, 0);
  for (int k = 0; k + 1 < n.z(); ++k)
    for (int j = 0; j + 1 < n.y(); ++j)
      for (int i = 0; i + 1 < n.x(); ++i) {
        const std::int64_t p = grid.index(i, j, k);
        for (int dir = 1; dir < 8; ++dir) {
          const std::int64_t q = p + step(dir);
          if (inside[p] != inside[q]) needed[p] = needed[q] = 1;
        }
      }
  std::vector<std::int64_t> needed_ids;
  for (std::int64_t p = 0; p < total; ++p)
    if (needed[p]) needed_ids.push_back(p);
  return needed_ids;
}

// X's closest points on the surface (target), with their faces and barycentric coordinates
// when asked.
void closest_all(const SurfaceBVH& bvh, const RowMatrix3& X, RowMatrix3& target, Eigen::VectorXi* face,
                 RowMatrix3* bary) {
  const Eigen::Index nv = X.rows();
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < nv; ++i) {
    const ClosestPoint cp = bvh.closest(X.row(i).transpose());
    target.row(i) = cp.point.transpose();
    if (face) (*face)[i] = cp.face;
    if (bary) bary->row(i) = cp.barycentric.transpose();
  }
}

// Tangential relaxation: each vertex half-way to its neighbours' mean within its tangent
// plane; returns the moved positions (not yet back on the surface).
RowMatrix3 tangential_relaxation(const Mesh& out) {
  const Eigen::Index nv = out.V.rows();
  RowMatrix3 normal = RowMatrix3::Zero(nv, 3), sum = RowMatrix3::Zero(nv, 3);
  Eigen::VectorXd cnt = Eigen::VectorXd::Zero(nv);
  for (Eigen::Index f = 0; f < out.F.rows(); ++f) {
    const Eigen::Vector3d w = face_normal(out.V, out.F, f);
    for (int j = 0; j < 3; ++j) {
      const int a = out.F(f, j), b = out.F(f, (j + 1) % 3);
      normal.row(a) += w.transpose();
      sum.row(a) += out.V.row(b);
      sum.row(b) += out.V.row(a);
      cnt[a] += 1;
      cnt[b] += 1;
    }
  }
  RowMatrix3 moved(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d x = out.V.row(i);
    Eigen::Vector3d nn = normal.row(i);
    const double len = nn.norm();
    if (len > 0) nn /= len;
    Eigen::Vector3d d = sum.row(i).transpose() / std::max(1.0, cnt[i]) - x;
    d -= nn * nn.dot(d);
    moved.row(i) = (x + 0.5 * d).transpose();
  }
  return moved;
}

// The marched vertices projected onto the surface (vertices of the closing surface stay), then
// relaxed tangentially relax_iterations times, each move guarded against flipping faces.
void project_and_relax(Mesh& out, const SurfaceBVH& bvh, const std::vector<bool>& synthetic, int relax_iterations) {
  const Eigen::Index nv = out.V.rows();
  RowMatrix3 target(nv, 3);
  closest_all(bvh, out.V, target, nullptr, nullptr);
  for (Eigen::Index i = 0; i < nv; ++i)
    if (synthetic[i]) target.row(i) = out.V.row(i);
  out.V = guarded_move(out.V, target, out.F);
  for (int it = 0; it < relax_iterations; ++it) {
    // Half-way to the neighbours' mean within the tangent plane, then back onto the surface.
    const RowMatrix3 moved = tangential_relaxation(out);
    RowMatrix3 target2(nv, 3);
    closest_all(bvh, moved, target2, nullptr, nullptr);
    for (Eigen::Index i = 0; i < nv; ++i)
      if (synthetic[i]) target2.row(i) = moved.row(i);
    out.V = guarded_move(out.V, target2, out.F);
  }
}

}  // namespace

RemeshResult remesh_isosurface_detailed(const Mesh& surface, const RemeshOptions& opts) {
  validate(surface, "remesh_isosurface");
  const double h = opts.voxel;
  if (!(h > 0) || !std::isfinite(h))
    throw InputError("remesh_isosurface: voxel must be a positive number of metres");
  if (opts.relax_iterations < 0) throw InputError("remesh_isosurface: negative relax_iterations");
  if (opts.close_radius < 0 || opts.close_radius > 8)
    throw InputError("remesh_isosurface: close_radius must lie in 0..8 voxels");
  const IsoGrid grid = remesh_grid(surface, opts);  // the sampling grid, also the one polygonised
  const Eigen::Vector3i n = grid.size;
  auto position = [&](std::int64_t id) { return grid.position(id); };

  std::vector<unsigned char> inside = inside_grid(surface, grid.origin, h, n);
  // Outside space a scanner cannot reach (cavities behind narrow openings, slits narrower
  // than the closing ball) counts as inside. Distances of those points are not used.
  std::vector<unsigned char> sealed;
  if (opts.close_radius > 0) {
    sealed = sealed_outside(inside, n, opts.close_radius, 3);
    for (size_t p = 0; p < sealed.size(); ++p)
      if (sealed[p]) inside[p] = 1;
  }
  auto is_sealed = [&](std::int64_t p) { return !sealed.empty() && sealed[p]; };

  // Signed distance (negative inside) at the endpoints of every edge that changes sign.
  const std::vector<std::int64_t> needed_ids = sign_change_points(grid, inside);
  if (needed_ids.empty())
    throw InputError("remesh_isosurface: the surface encloses no grid point at a voxel of " +
                     std::to_string(h) + " m (open, inside-out or too thin)");
  const SurfaceBVH bvh(surface);
  std::unordered_map<std::int64_t, double> value;
  value.reserve(needed_ids.size() * 2);
  std::vector<double> needed_value(needed_ids.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t s = 0; s < static_cast<std::int64_t>(needed_ids.size()); ++s) {
    if (is_sealed(needed_ids[s])) {
      needed_value[s] = -h;
      continue;
    }
    const double d = std::sqrt(bvh.closest(position(needed_ids[s])).distance2);
    const double m = std::max(d, 1e-9 * h);  // never exactly zero: no vertex on a grid point
    needed_value[s] = inside[needed_ids[s]] ? -m : m;
  }
  for (size_t s = 0; s < needed_ids.size(); ++s) value.emplace(needed_ids[s], needed_value[s]);

  // Marching tetrahedra over the inside flags; the signed distances are known only in the
  // band of nodes next to the surface, which is all the edge crossings need.
  MarchedSurface marched = marching_tetrahedra(grid, inside, [&](std::int64_t a, std::int64_t b) {
    const double fa = value.at(a), fb = value.at(b);
    double t = fa / (fa - fb);
    const bool sa = is_sealed(a), sb = is_sealed(b);
    if (sa != sb) {
      // A sealed point's distance is to the cavity's wall, not to the surface being made:
      // place the vertex at the open endpoint's distance from it, along the edge.
      const double length = (position(b) - position(a)).norm();
      t = sa ? 1.0 - fb / length : fa / length;
    }
    return std::clamp(t, 1e-3, 1.0 - 1e-3);
  });
  // Vertices on the closing surface (an edge with a sealed end) are not on the input.
  std::vector<bool> synthetic(marched.vertex_edge.size());
  for (size_t v = 0; v < synthetic.size(); ++v)
    synthetic[v] = is_sealed(marched.vertex_edge[v][0]) || is_sealed(marched.vertex_edge[v][1]);

  RemeshResult result;
  result.grid_size = n;
  result.closing_vertices = std::count(synthetic.begin(), synthetic.end(), true);
  Mesh& out = result.mesh;
  out = std::move(marched.mesh);
  if (opts.project) project_and_relax(out, bvh, synthetic, opts.relax_iterations);
  const Eigen::Index nv = out.V.rows();
  result.source_face.resize(nv);
  result.source_barycentric.resize(nv, 3);
  RowMatrix3 unused(nv, 3);
  closest_all(bvh, out.V, unused, &result.source_face, &result.source_barycentric);
  return result;
}

Mesh remesh_isosurface(const Mesh& surface, double voxel) {
  RemeshOptions o;
  o.voxel = voxel;
  return remesh_isosurface_detailed(surface, o).mesh;
}

}  // namespace baresa
