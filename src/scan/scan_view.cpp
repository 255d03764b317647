#include <Eigen/Geometry>
#include <algorithm>
#include <baresa/scan/scan_view.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace baresa {

namespace {

// The q-quantile of n_f · t over the normals (a fraction q of them lie below it).
double normal_quantile(const std::vector<Eigen::Vector3d>& normals, const Eigen::Vector3d& t, double q,
                       std::vector<double>& buffer) {
  buffer.resize(normals.size());
  for (std::size_t i = 0; i < normals.size(); ++i) buffer[i] = normals[i].dot(t);
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(normals.size()));
  std::nth_element(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(k), buffer.end());
  return buffer[k];
}

// The rim's faces (those with an edge no other face shares), each with the mean of its
// vertices' area-weighted normals (a scan's noise tilts single faces by 10–20°; the vertex
// normals average it over a ring).
std::vector<Eigen::Vector3d> rim_normals(const Mesh& scan) {
  Eigen::MatrixXd vertex = Eigen::MatrixXd::Zero(scan.V.rows(), 3);
  std::map<std::pair<int, int>, int> edge_faces;
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    const Eigen::Vector3d a = scan.V.row(scan.F(f, 0)), b = scan.V.row(scan.F(f, 1)), c = scan.V.row(scan.F(f, 2));
    const Eigen::RowVector3d w = (b - a).cross(c - a).transpose();
    for (int k = 0; k < 3; ++k) {
      vertex.row(scan.F(f, k)) += w;
      ++edge_faces[std::minmax(scan.F(f, k), scan.F(f, (k + 1) % 3))];
    }
  }
  for (Eigen::Index v = 0; v < vertex.rows(); ++v)
    if (vertex.row(v).norm() > 0) vertex.row(v).normalize();
  std::vector<Eigen::Vector3d> normals;
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    bool rim = false;
    for (int k = 0; k < 3; ++k) rim = rim || edge_faces[std::minmax(scan.F(f, k), scan.F(f, (k + 1) % 3))] == 1;
    const Eigen::Vector3d n = (vertex.row(scan.F(f, 0)) + vertex.row(scan.F(f, 1)) + vertex.row(scan.F(f, 2))).transpose();
    if (rim && n.norm() > 0) normals.push_back(n.normalized());
  }
  return normals;
}

}  // namespace

ScanView scan_view(const Mesh& scan) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    const Eigen::Vector3d a = scan.V.row(scan.F(f, 0)), b = scan.V.row(scan.F(f, 1)), c = scan.V.row(scan.F(f, 2));
    const Eigen::Vector3d w = 0.5 * (b - a).cross(c - a);  // a_f n_f
    sum += w;
    area += w.norm();
  }
  ScanView v;
  const double len = sum.norm();
  v.openness = area > 0 ? len / area : 0.0;
  if (!(len > 0)) return v;
  // The area vector leans towards where the visible layer is deep along its rim (14° on
  // average on simulated one-camera scans of bodies). The camera's direction is better read
  // from the rim itself: along the silhouette the surface turns away from the camera, so the
  // rim's faces are the most oblique ones seen, all round it (occlusion and hole rims face the
  // camera more), and the direction that raises the least favourable of them (the 10 %
  // quantile of n · t over the rim's faces) is the camera's: 3.6° on average on the same scans,
  // 1.7° on an ellipsoid whose area vector is 14° off (docs/registration.md). Pattern search on
  // the sphere from the area vector.
  const std::vector<Eigen::Vector3d> normals = rim_normals(scan);
  Eigen::Vector3d t = sum / len;
  if (normals.size() >= 20) {
    std::vector<double> buffer;
    constexpr double q = 0.10;
    double best = normal_quantile(normals, t, q, buffer);
    for (double step = 0.2; step > 1e-3; step *= 0.5) {
      for (bool improved = true; improved;) {
        improved = false;
        const Eigen::Vector3d a = t.unitOrthogonal(), b = t.cross(a);
        for (int k = 0; k < 8 && !improved; ++k) {
          const double angle = 2 * M_PI * k / 8;
          const Eigen::Vector3d c = (t + step * (std::cos(angle) * a + std::sin(angle) * b)).normalized();
          const double value = normal_quantile(normals, c, q, buffer);
          if (value > best) best = value, t = c, improved = true;
        }
      }
    }
  }
  v.toward = t;
  return v;
}

std::vector<bool> faces_seen_from(const Mesh& mesh, const Eigen::Vector3d& toward_in, double grazing_deg,
                                  double pixel_size) {
  std::vector<bool> seen(static_cast<std::size_t>(mesh.F.rows()), false);
  if (mesh.F.rows() == 0 || !(toward_in.norm() > 0)) return seen;
  const Eigen::Vector3d toward = toward_in.normalized();
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.V.colwise().maxCoeff().transpose();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double extent = (hi - lo).norm();
  // At most 4096 pixels across the bounding sphere's diameter.
  const double px = std::max(pixel_size, extent / 4096.0);
  const int size = static_cast<int>(std::ceil(extent / px)) + 2;
  const double cos_grazing = std::cos(grazing_deg * M_PI / 180.0);
  // The screen's axes: right ⟂ toward, horizontal where toward is not vertical.
  const Eigen::Vector3d helper = std::abs(toward.y()) < 0.99 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d right = helper.cross(toward).normalized();
  const Eigen::Vector3d up = toward.cross(right);
  // Screen coordinates in pixels (x right, y down), depth larger = nearer.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> P(mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Eigen::Vector3d d = mesh.V.row(i).transpose() - centre;
    P(i, 0) = 0.5 * size + right.dot(d) / px;
    P(i, 1) = 0.5 * size - up.dot(d) / px;
    P(i, 2) = toward.dot(d);
  }
  std::vector<double> depth(static_cast<std::size_t>(size) * size, -std::numeric_limits<double>::infinity());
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
        double& slot = depth[static_cast<std::size_t>(y) * size + x];
        if (z > slot) slot = z;
      }
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d va = mesh.V.row(mesh.F(f, 0)), vb = mesh.V.row(mesh.F(f, 1)), vc = mesh.V.row(mesh.F(f, 2));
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
    const double zb = depth[static_cast<std::size_t>(y) * size + x];
    // The buffer holds the nearest depth at the pixel centre, up to 0.71 px from the
    // centroid: allow this face's own depth slope over that distance plus a pixel.
    const double tan_view = std::sqrt(std::max(0.0, 1 - cos_view * cos_view)) / cos_view;
    const double tol = px * (1.0 + 1.5 * tan_view);
    if (!(zb > -std::numeric_limits<double>::infinity()) || cz >= zb - tol) seen[static_cast<std::size_t>(f)] = true;
  }
  return seen;
}

Faces faces_seen_by_view(const Mesh& body, const Eigen::Vector3d& toward, double mean_edge) {
  const double edge = mean_edge > 0 ? mean_edge : mean_edge_length(body);
  const std::vector<bool> seen = faces_seen_from(body, toward, 80.0, std::max(0.005, 0.5 * edge));
  const Eigen::Index count = std::count(seen.begin(), seen.end(), true);
  if (count == 0) return body.F;
  Faces kept(count, 3);
  Eigen::Index k = 0;
  for (Eigen::Index f = 0; f < body.F.rows(); ++f)
    if (seen[static_cast<std::size_t>(f)]) kept.row(k++) = body.F.row(f);
  return kept;
}

}  // namespace baresa
