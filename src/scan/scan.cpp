#include <algorithm>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/scan/mesh_cleanup.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/scan.hpp>
#include <cmath>
#include <limits>

namespace baresa {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Independent seeds for the random steps (SplitMix64 finaliser of seed + stream).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Eigen::Vector3d centroid(const Mesh& m, Eigen::Index f) {
  return (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
}

}  // namespace

Eigen::VectorXd add_normal_noise(Mesh& mesh, double sigma, std::uint64_t seed) {
  Vertices normal = Vertices::Zero(mesh.V.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    const Eigen::RowVector3d w = (b - a).cross(c - a).transpose();  // area-weighted
    for (int j = 0; j < 3; ++j) normal.row(mesh.F(f, j)) += w;
  }
  DeterministicRandom rng(seed);
  Eigen::VectorXd offset(mesh.V.rows());
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    offset[i] = sigma * rng.normal();
    const double len = normal.row(i).norm();
    if (len > 0) mesh.V.row(i) += offset[i] / len * normal.row(i);
  }
  return offset;
}

std::vector<bool> hole_faces(const Mesh& mesh, int count, double mean_radius, std::uint64_t seed,
                             std::vector<Eigen::Vector3d>* centres_out) {
  std::vector<bool> hole(mesh.F.rows(), false);
  if (count <= 0 || mesh.F.rows() == 0) return hole;
  std::vector<double> cumulative(mesh.F.rows());
  double total = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  DeterministicRandom rng(seed);
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  for (int h = 0; h < count; ++h) {
    Eigen::Vector3d centre;
    double radius = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      // Area-uniform point: a face by area, then uniform barycentrics (sqrt trick).
      const double pick = rng.uniform() * total;
      const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), pick);
      const Eigen::Index f = std::min<Eigen::Index>(it - cumulative.begin(), mesh.F.rows() - 1);
      const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
      centre = (1 - r1) * mesh.V.row(mesh.F(f, 0)).transpose() +
               r1 * (1 - r2) * mesh.V.row(mesh.F(f, 1)).transpose() +
               r1 * r2 * mesh.V.row(mesh.F(f, 2)).transpose();
      radius = mean_radius * (0.5 + rng.uniform());
      // Keep patches apart by at least one mean radius so each leaves its own boundary.
      bool apart = true;
      for (size_t k = 0; k < centres.size(); ++k)
        if ((centres[k] - centre).norm() < radii[k] + radius + mean_radius) apart = false;
      if (apart) break;
    }
    centres.push_back(centre);
    radii.push_back(radius);
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d c = centroid(mesh, f);
    for (size_t k = 0; k < centres.size(); ++k)
      if ((c - centres[k]).squaredNorm() <= radii[k] * radii[k]) {
        hole[f] = true;
        break;
      }
  }
  if (centres_out) *centres_out = centres;
  return hole;
}

std::vector<bool> visible_faces(const Mesh& mesh, int cameras, double elevation_deg,
                                double grazing_deg, double pixel_size) {
  std::vector<bool> seen(mesh.F.rows(), false);
  if (cameras < 1 || mesh.F.rows() == 0) return seen;
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.V.colwise().maxCoeff().transpose();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double extent = (hi - lo).norm();
  // At most 4096 pixels across the bounding sphere's diameter.
  const double px = std::max(pixel_size, extent / 4096.0);
  const int size = static_cast<int>(std::ceil(extent / px)) + 2;
  const double el = elevation_deg * kPi / 180.0;
  const double cos_grazing = std::cos(grazing_deg * kPi / 180.0);
  std::vector<double> depth(static_cast<size_t>(size) * size);
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> P(mesh.V.rows(), 3);
  for (int cam = 0; cam < cameras; ++cam) {
    const double az = 2.0 * kPi * cam / cameras;
    // Towards the camera: azimuth about +Y from +Z, raised by the elevation.
    const Eigen::Vector3d toward(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    const Eigen::Vector3d right = Eigen::Vector3d(0, 1, 0).cross(toward).normalized();
    const Eigen::Vector3d up = toward.cross(right);
    // Screen coordinates in pixels (x right, y down), depth larger = nearer.
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      const Eigen::Vector3d d = mesh.V.row(i).transpose() - centre;
      P(i, 0) = 0.5 * size + right.dot(d) / px;
      P(i, 1) = 0.5 * size - up.dot(d) / px;
      P(i, 2) = toward.dot(d);
    }
    std::fill(depth.begin(), depth.end(), -std::numeric_limits<double>::infinity());
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
      const double ax = P(a, 0), ay = P(a, 1), bx = P(b, 0), by = P(b, 1), cx = P(c, 0), cy = P(c, 1);
      const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
      if (!(std::abs(area) > 1e-12)) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
      const int x1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
      const int y1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}))));
      const double inv = 1.0 / area;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double sx = x + 0.5, sy = y + 0.5;
          const double wa = ((bx - sx) * (cy - sy) - (by - sy) * (cx - sx)) * inv;
          const double wb = ((cx - sx) * (ay - sy) - (cy - sy) * (ax - sx)) * inv;
          const double wc = 1.0 - wa - wb;
          if (wa < 0 || wb < 0 || wc < 0) continue;
          const double z = wa * P(a, 2) + wb * P(b, 2) + wc * P(c, 2);
          double& slot = depth[static_cast<size_t>(y) * size + x];
          if (z > slot) slot = z;
        }
    }
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      if (seen[f]) continue;
      const Eigen::Vector3d va = mesh.V.row(mesh.F(f, 0)), vb = mesh.V.row(mesh.F(f, 1)),
                            vc = mesh.V.row(mesh.F(f, 2));
      const Eigen::Vector3d w = (vb - va).cross(vc - va);
      const double len = w.norm();
      if (!(len > 0)) continue;
      const double cos_view = w.dot(toward) / len;
      if (cos_view <= cos_grazing) continue;  // facing away, or too oblique to capture
      const double cx = (P(mesh.F(f, 0), 0) + P(mesh.F(f, 1), 0) + P(mesh.F(f, 2), 0)) / 3;
      const double cy = (P(mesh.F(f, 0), 1) + P(mesh.F(f, 1), 1) + P(mesh.F(f, 2), 1)) / 3;
      const double cz = (P(mesh.F(f, 0), 2) + P(mesh.F(f, 1), 2) + P(mesh.F(f, 2), 2)) / 3;
      const int x = std::clamp(static_cast<int>(std::floor(cx)), 0, size - 1);
      const int y = std::clamp(static_cast<int>(std::floor(cy)), 0, size - 1);
      const double zb = depth[static_cast<size_t>(y) * size + x];
      // The buffer holds the nearest depth at the pixel centre, up to 0.71 px from the
      // centroid: allow this face's own depth slope over that distance plus a pixel.
      const double tan_view = std::sqrt(std::max(0.0, 1 - cos_view * cos_view)) / cos_view;
      const double tol = px * (1.0 + 1.5 * tan_view);
      if (!(zb > -std::numeric_limits<double>::infinity()) || cz >= zb - tol) seen[f] = true;
    }
  }
  return seen;
}

void check_scan_options(const ScanOptions& opts) {
  check_positive("scan", "voxel", opts.voxel);
  check_non_negative("scan", "noise", opts.noise);
  // Placing the holes costs holes².
  check_integer_range("scan", "holes", opts.holes, 0, max_scan_holes);
  if (opts.holes > 0) check_positive("scan", "hole_radius", opts.hole_radius);
  check_integer_range("scan", "cameras", opts.cameras, 1, 64);
  check_integer_range("scan", "close_radius", opts.close_radius, 0, 16);
  if (!(opts.grazing_deg > 0 && opts.grazing_deg <= 90))
    throw InputError("simulate_scan: grazing angle must lie in (0, 90] degrees");
  if (!(opts.min_component_fraction >= 0 && opts.min_component_fraction <= 1))
    throw InputError("simulate_scan: min_component_fraction must lie in [0, 1]");
}

ScanResult scan_meshed_surface(const Mesh& surface, const Eigen::VectorXi& source_face,
                               const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& source_barycentric,
                               const ScanOptions& opts) {
  validate(surface, "simulate_scan");
  if (source_face.size() != surface.V.rows() || source_barycentric.rows() != surface.V.rows())
    throw InputError("simulate_scan: " + std::to_string(source_face.size()) + " source faces and " +
                     std::to_string(source_barycentric.rows()) + " barycentric rows for " +
                     std::to_string(surface.V.rows()) + " vertices");
  check_scan_options(opts);
  ScanResult out;
  out.remeshed_vertices = surface.V.rows();
  Mesh mesh = surface;
  std::vector<int> origin(mesh.V.rows());  // scan vertex -> input vertex
  for (size_t i = 0; i < origin.size(); ++i) origin[i] = static_cast<int>(i);
  auto apply = [&](const std::vector<bool>& keep) {
    std::vector<int> map;
    mesh = keep_faces(mesh, keep, &map);
    for (auto& m : map) m = origin[m];
    origin.swap(map);
  };
  if (opts.partial)
    apply(visible_faces(mesh, opts.cameras, opts.camera_elevation_deg, opts.grazing_deg,
                        opts.voxel / 4));
  if (opts.holes > 0 && mesh.F.rows() > 0) {
    std::vector<Eigen::Vector3d> centres;
    std::vector<bool> cut = hole_faces(mesh, opts.holes, opts.hole_radius, derive_seed(opts.seed, 1), &centres);
    out.holes_cut = static_cast<int>(centres.size());
    for (auto&& c : cut) c = !c;
    apply(cut);
  }
  // Clean-up: no pinched (non-manifold) vertices, no tiny disconnected bits.
  if (mesh.F.rows() > 0) apply(manifold_vertex_faces(mesh));
  if (mesh.F.rows() > 0) {
    std::vector<int> label;
    const int nc = face_components(mesh, label);
    std::vector<long> size(nc, 0);
    for (int l : label) ++size[l];
    const long largest = *std::max_element(size.begin(), size.end());
    const double limit = opts.min_component_fraction * static_cast<double>(largest);
    std::vector<bool> keep(mesh.F.rows());
    for (size_t f = 0; f < keep.size(); ++f) keep[f] = static_cast<double>(size[label[f]]) >= limit;
    apply(keep);
  }
  if (mesh.F.rows() == 0) throw InputError("simulate_scan: nothing of the surface is left");

  out.source_face.resize(mesh.V.rows());
  out.source_barycentric.resize(mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    out.source_face[i] = source_face[origin[i]];
    out.source_barycentric.row(i) = source_barycentric.row(origin[i]);
  }
  if (opts.noise > 0)
    out.noise_offset = add_normal_noise(mesh, opts.noise, derive_seed(opts.seed, 2));
  else
    out.noise_offset = Eigen::VectorXd::Zero(mesh.V.rows());
  out.mesh = std::move(mesh);
  return out;
}

ScanResult simulate_scan_detailed(const Mesh& posed_body, const ScanOptions& opts) {
  check_scan_options(opts);  // before the (expensive) re-meshing
  validate(posed_body, "simulate_scan");
  RemeshOptions ro;
  ro.voxel = opts.voxel;
  ro.project = opts.project;
  ro.relax_iterations = opts.relax_iterations;
  ro.close_radius = opts.close_radius;
  const RemeshResult r = remesh_isosurface_detailed(posed_body, ro);
  return scan_meshed_surface(r.mesh, r.source_face, r.source_barycentric, opts);
}

Mesh simulate_scan(const Mesh& posed_body, const ScanOptions& opts) {
  return simulate_scan_detailed(posed_body, opts).mesh;
}

}  // namespace baresa
