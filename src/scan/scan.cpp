#include <algorithm>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/scan/mesh_cleanup.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/scan/scan_view.hpp>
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
  const double el = elevation_deg * kPi / 180.0;
  for (int cam = 0; cam < cameras; ++cam) {
    const double az = 2.0 * kPi * cam / cameras;
    // Towards the camera: azimuth about +Y from +Z, raised by the elevation.
    const Eigen::Vector3d toward(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    const std::vector<bool> by_camera = faces_seen_from(mesh, toward, grazing_deg, pixel_size);
    for (std::size_t f = 0; f < seen.size(); ++f) seen[f] = seen[f] || by_camera[f];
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
