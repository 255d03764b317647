// Double-precision reference of the split H2 metric (the oracle of the OpenCL kernels).
#include <baresa/h2/h2_reference.hpp>

#include <Eigen/Dense>
#include <cmath>

namespace baresa::h2ref {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat32 = Eigen::Matrix<double, 3, 2>;

Vec3 row(const Vertices& X, int i) { return X.row(i).transpose(); }

// cot of the angle at corner k of face (q0, q1, q2): a·b / |a×b| with a, b the two edges
// leaving corner k.
double corner_cot(const Vec3& qk, const Vec3& qi, const Vec3& qj) {
  const Vec3 a = qi - qk, b = qj - qk;
  return a.dot(b) / a.cross(b).norm();
}

// Masses M_i = Σ_{f∋i} A_f / 3 and the stiffness applied to h,
// (W h)_i = ½ Σ_{j~i} (cot α_ij + cot β_ij)(h_i - h_j), assembled edge by edge per face.
void mass_and_stiffness(const Faces& F, const Vertices& q, const Vertices& h,
                        Eigen::VectorXd& M, Vertices& Wh) {
  M = Eigen::VectorXd::Zero(q.rows());
  Wh = Vertices::Zero(q.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int idx[3] = {F(f, 0), F(f, 1), F(f, 2)};
    const Vec3 e1 = row(q, idx[1]) - row(q, idx[0]), e2 = row(q, idx[2]) - row(q, idx[0]);
    const double A = 0.5 * e1.cross(e2).norm();
    for (int c = 0; c < 3; ++c) {
      M(idx[c]) += A / 3.0;
      // The edge opposite corner c joins i and j.
      const int k = idx[c], i = idx[(c + 1) % 3], j = idx[(c + 2) % 3];
      const double cot = corner_cot(row(q, k), row(q, i), row(q, j));
      const Vec3 t = 0.5 * cot * (row(h, i) - row(h, j));
      Wh.row(i) += t.transpose();
      Wh.row(j) -= t.transpose();
    }
  }
}

}  // namespace

H2Terms terms(const Faces& F, const VertexFaceIncidence& incidence, const H2Parameters& p,
              const Vertices& q, const Vertices& h, const Vertices& k) {
  H2Terms T;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int i0 = F(f, 0), i1 = F(f, 1), i2 = F(f, 2);
    Mat32 alpha, xh, xk;
    alpha << row(q, i1) - row(q, i0), row(q, i2) - row(q, i0);
    xh << row(h, i1) - row(h, i0), row(h, i2) - row(h, i0);
    xk << row(k, i1) - row(k, i0), row(k, i2) - row(k, i0);
    const Mat2 g = alpha.transpose() * alpha;
    const Mat2 gi = g.inverse();
    const Vec3 cr = alpha.col(0).cross(alpha.col(1));
    const double A = 0.5 * cr.norm();
    const Vec3 n = cr / cr.norm();
    const Mat2 X = alpha.transpose() * xh, Y = alpha.transpose() * xk;
    const Mat2 Xs = 0.5 * (X + X.transpose()), Xa = 0.5 * (X - X.transpose());
    const Mat2 Ys = 0.5 * (Y + Y.transpose()), Ya = 0.5 * (Y - Y.transpose());
    const double tau_h = 0.5 * (gi * X).trace(), tau_k = 0.5 * (gi * Y).trace();
    const double shear = (gi * Xs * gi * Ys).trace() - 2.0 * tau_h * tau_k;
    const double stretch = 2.0 * tau_h * tau_k;
    const Eigen::RowVector2d nh = n.transpose() * xh, nk = n.transpose() * xk;
    const double bending = nh * gi * nk.transpose();
    const double rotation = -(gi * Xa * gi * Ya).trace();
    T.a1 += p.a1 * A * shear;
    T.b1 += p.b1 * A * stretch;
    T.c1 += p.c1 * A * bending;
    T.d1 += p.d1 * A * rotation;
  }
  Eigen::VectorXd M;
  Vertices Wh, Wk;
  mass_and_stiffness(F, q, h, M, Wh);
  mass_and_stiffness(F, q, k, M, Wk);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    if (incidence.valence(i) == 0) continue;  // no mass, no stiffness
    T.a0 += p.a0 * M(i) * h.row(i).dot(k.row(i));
    T.a2 += p.a2 * Wh.row(i).dot(Wk.row(i)) / M(i);
  }
  return T;
}

namespace {

// The a0 and a2 terms of every vertex (masses M, z = (W h)_i) and, when `want`, their adjoints
// with respect to z and M_i and the a0 term's gradient in h.
void vertex_terms(const VertexFaceIncidence& incidence, const H2Parameters& p, const Vertices& h,
                  const Eigen::VectorXd& M, const Vertices& Wh, bool want, H2Terms& T, Vertices& zbar,
                  Eigen::VectorXd& Mbar, Vertices& gh) {
  const Eigen::Index nV = Mbar.size();  // q's vertices
  for (Eigen::Index i = 0; i < nV; ++i) {
    if (incidence.valence(i) == 0) continue;
    const Vec3 z = row(Wh, static_cast<int>(i)), hi = row(h, static_cast<int>(i));
    const double z2 = z.squaredNorm(), h2 = hi.squaredNorm();
    T.a0 += p.a0 * M(i) * h2;
    T.a2 += p.a2 * z2 / M(i);
    if (!want) continue;
    zbar.row(i) = (2.0 * p.a2 / M(i)) * z.transpose();
    Mbar(i) = -p.a2 * z2 / (M(i) * M(i)) + p.a0 * h2;
    gh.row(i) += (2.0 * p.a0 * M(i)) * hi.transpose();
  }
}

// The adjoint of one face's share (corners idx, positions Q3, velocities H3) of the masses and
// the cotangent Laplacian, from the vertices' adjoints zbar and Mbar: A_f = sD/2 feeds M of its
// corners; cot_k = dot_k / sD. Adds to the corners' q and h adjoints qb, hb; returns the
// adjoint of sD.
double mass_laplacian_adjoint(const int (&idx)[3], const Vec3 (&Q3)[3], const Vec3 (&H3)[3], const Vertices& zbar,
                              const Eigen::VectorXd& Mbar, double sD, Vec3 (&qb)[3], Vec3 (&hb)[3]) {
  Vec3 zb[3];
  double Ab = 0;
  for (int k = 0; k < 3; ++k) {
    zb[k] = row(zbar, idx[k]);
    Ab += Mbar(idx[k]) / 3.0;
  }
  double sb = 0.5 * Ab;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const Vec3 a = Q3[i] - Q3[k], b = Q3[j] - Q3[k];
    const double cot = a.dot(b) / sD;
    // Edge (i, j) adds ½ cot (h_i - h_j) to z_i and its negative to z_j.
    const Vec3 dz = zb[i] - zb[j];
    const double cotb = 0.5 * (H3[i] - H3[j]).dot(dz);
    hb[i] += 0.5 * cot * dz;
    hb[j] -= 0.5 * cot * dz;
    const double dotb = cotb / sD;
    sb -= cotb * cot / sD;
    qb[i] += dotb * b;
    qb[j] += dotb * a;
    qb[k] -= dotb * (a + b);
  }
  return sb;
}

// Face f's four terms (shear, stretch, bending, rotation) added to T in polynomial form and,
// when `want`, the adjoint of everything the face feeds (its terms, its masses and its
// Laplacian edges, through zbar and Mbar) added to gq and gh.
void face_terms(const Faces& F, Eigen::Index f, const H2Parameters& p, const Vertices& q, const Vertices& h,
                const Vertices& zbar, const Eigen::VectorXd& Mbar, bool want, H2Terms& T, Vertices& gq,
                Vertices& gh) {
  const int idx[3] = {F(f, 0), F(f, 1), F(f, 2)};
  const Vec3 q0 = row(q, idx[0]), q1 = row(q, idx[1]), q2 = row(q, idx[2]);
  const Vec3 h0 = row(h, idx[0]), h1 = row(h, idx[1]), h2 = row(h, idx[2]);
  const Vec3 e1 = q1 - q0, e2 = q2 - q0, d1 = h1 - h0, d2 = h2 - h0;
  const double g11 = e1.dot(e1), g12 = e1.dot(e2), g22 = e2.dot(e2);
  const Vec3 c = e1.cross(e2);
  const double D = c.dot(c), sD = std::sqrt(D);  // D = det g = |e1×e2|²
  // X = αᵀξ_h: X_ab = e_a·d_b; symmetric part (x11, y; y, x22), antisymmetric part w.
  const double x11 = e1.dot(d1), X12 = e1.dot(d2), X21 = e2.dot(d1), x22 = e2.dot(d2);
  const double y = 0.5 * (X12 + X21), w = 0.5 * (X12 - X21);
  // N = adj(g) X_s (so g⁻¹X_s = N / D).
  const double N11 = g22 * x11 - g12 * y, N12 = g22 * y - g12 * x22;
  const double N21 = g11 * y - g12 * x11, N22 = g11 * x22 - g12 * y;
  const double trN = N11 + N22;
  const double trN2 = N11 * N11 + 2.0 * N12 * N21 + N22 * N22;
  // Bending: c·d_b = |c| n·d_b.
  const double cu1 = c.dot(d1), cu2 = c.dot(d2);
  const double Pb = g22 * cu1 * cu1 - 2.0 * g12 * cu1 * cu2 + g11 * cu2 * cu2;
  // A·density = ½ Q_term D^{-3/2}.
  const double inv = 0.5 / (D * sD);
  const double shear = inv * (trN2 - 0.5 * trN * trN);
  const double stretch = inv * 0.5 * trN * trN;
  const double bending = inv * Pb;
  const double rotation = w * w / sD;
  T.a1 += p.a1 * shear;
  T.b1 += p.b1 * stretch;
  T.c1 += p.c1 * bending;
  T.d1 += p.d1 * rotation;
  if (!want) return;

  const double Q = p.a1 * (trN2 - 0.5 * trN * trN) + p.b1 * 0.5 * trN * trN + p.c1 * Pb +
                   p.d1 * 2.0 * w * w * D;
  const double Qb = inv;                     // ∂φ/∂Q, φ = ½ Q D^{-3/2}
  double Db = -1.5 * Q * inv / D;            // ∂φ/∂D at fixed Q
  Db += Qb * 2.0 * p.d1 * w * w;             // rotation's Q = 2 d1 w² D
  const double wb = Qb * 4.0 * p.d1 * w * D;
  const double N11b = Qb * (2.0 * p.a1 * N11 + (p.b1 - p.a1) * trN);
  const double N22b = Qb * (2.0 * p.a1 * N22 + (p.b1 - p.a1) * trN);
  const double N12b = Qb * 2.0 * p.a1 * N21, N21b = Qb * 2.0 * p.a1 * N12;
  double g11b = N21b * y + N22b * x22 + Qb * p.c1 * cu2 * cu2;
  double g12b = -(N11b * y + N12b * x22 + N21b * x11 + N22b * y) - 2.0 * Qb * p.c1 * cu1 * cu2;
  double g22b = N11b * x11 + N12b * y + Qb * p.c1 * cu1 * cu1;
  const double x11b = N11b * g22 - N21b * g12;
  const double yb = -N11b * g12 + N12b * g22 + N21b * g11 - N22b * g12;
  const double x22b = -N12b * g12 + N22b * g11;
  const double cu1b = Qb * 2.0 * p.c1 * (g22 * cu1 - g12 * cu2);
  const double cu2b = Qb * 2.0 * p.c1 * (g11 * cu2 - g12 * cu1);
  const double X12b = 0.5 * (yb + wb), X21b = 0.5 * (yb - wb);

  // Mass and Laplacian adjoints: A_f = sD/2 feeds M of its corners; cot_k = dot_k / sD.
  const Vec3 Q3[3] = {q0, q1, q2}, H3[3] = {h0, h1, h2};
  Vec3 qb[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  Vec3 hb[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  Db += mass_laplacian_adjoint(idx, Q3, H3, zbar, Mbar, sD, qb, hb) / (2.0 * sD);

  // Back to the edges e1, e2 and the differences d1, d2.
  const Vec3 cb = cu1b * d1 + cu2b * d2 + 2.0 * Db * c;  // D = c·c
  Vec3 e1b = 2.0 * g11b * e1 + g12b * e2 + x11b * d1 + X12b * d2 + e2.cross(cb);
  Vec3 e2b = g12b * e1 + 2.0 * g22b * e2 + X21b * d1 + x22b * d2 + cb.cross(e1);
  const Vec3 d1b = x11b * e1 + X21b * e2 + cu1b * c;
  const Vec3 d2b = X12b * e1 + x22b * e2 + cu2b * c;
  qb[1] += e1b;
  qb[2] += e2b;
  qb[0] -= e1b + e2b;
  hb[1] += d1b;
  hb[2] += d2b;
  hb[0] -= d1b + d2b;
  for (int k = 0; k < 3; ++k) {
    gq.row(idx[k]) += qb[k].transpose();
    gh.row(idx[k]) += hb[k].transpose();
  }
}

}  // namespace

double energy_and_gradients(const Faces& F, const VertexFaceIncidence& incidence,
                            const H2Parameters& p, const Vertices& q, const Vertices& h,
                            H2Terms* terms_out, Vertices* grad_q, Vertices* grad_h) {
  const Eigen::Index nV = q.rows();
  const bool want = grad_q || grad_h;
  Vertices gq = Vertices::Zero(want ? nV : 0, 3), gh = Vertices::Zero(want ? nV : 0, 3);
  H2Terms T;

  // Pass 1: masses and W h (per face, per corner, summed per vertex).
  Eigen::VectorXd M;
  Vertices Wh;
  mass_and_stiffness(F, q, h, M, Wh);

  // Per vertex: the a0 and a2 terms and their adjoints with respect to z = (W h)_i and M_i.
  Vertices zbar = Vertices::Zero(nV, 3);
  Eigen::VectorXd Mbar = Eigen::VectorXd::Zero(nV);
  vertex_terms(incidence, p, h, M, Wh, want, T, zbar, Mbar, gh);

  // Pass 2 per face: the four face terms in polynomial form and the adjoint of everything.
  for (Eigen::Index f = 0; f < F.rows(); ++f) face_terms(F, f, p, q, h, zbar, Mbar, want, T, gq, gh);
  if (terms_out) *terms_out = T;
  if (grad_q) *grad_q = std::move(gq);
  if (grad_h) *grad_h = std::move(gh);
  return T.total();
}

}  // namespace baresa::h2ref
