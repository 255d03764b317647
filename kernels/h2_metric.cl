// Split H2 metric (docs/theory.md §1-3): G_{m_s}(Δ_s, Δ_s) for S segments at once, its six terms and
// its hand-derived adjoint. Host defines: REAL_DOUBLE (fp64; else fp32) and LANES (8 or 16).
//
// Layout:
//   mid[s][v][3], del[s][v][3]   foot points m_s and tangent vectors Δ_s (fp32: also the low
//                                parts mid_lo, del_lo, see DIFF below)
//   faces[c][f]                  corner c of face f, faces padded to whole work-groups by
//                                repeating face 0 (their results are never read)
//   ell[k][v] = 3 f + c: vertex -> corner incidence, k-th entry sorted by face, -1 past the
//                valence (ELL layout, vertices padded like faces)
//   per-corner outputs are blocked by LANES faces, [s][f / LANES][row][f % LANES] (see
//   BLOCKED), so the face kernels store whole vectors and a vertex's gather of one corner
//   touches a few neighbouring cache lines; face energies are [s][k][f].
// Passes (no atomics; every per-vertex sum runs over the incidence list in fixed order):
//   1 h2_face_forward    per face: area and per-corner contributions to (W h)
//   2 h2_vertex_adjoint  per vertex: M_v, (W h)_v, the a0 and a2 terms and their adjoints
//   3 h2_face_energy / h2_face_backward  per face: the four face terms (and the per-corner
//                        gradient with respect to the foot point, qb, and tangent vector, hb)
//   4 h2_gather_segments: per-vertex sums of the per-corner gradients, per segment;
//     h2_combine_path: the gradient with respect to every path point from those
//   5 h2_block_sums: fixed-order partial sums of the energies (finished on the host in double)
//
// The face kernels process LANES faces per work-item as the lanes of OpenCL vectors: PoCL 3.1
// does not vectorise these kernels across work-items (docs/performance.md "Kernels on CPUs
// (PoCL)"), so it is done by hand.
#ifdef REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#else
typedef float real;
typedef float3 real3;
#endif

#ifndef LANES
#define LANES 8
#endif
#if LANES == 8
#ifdef REAL_DOUBLE
typedef double8 realv;
#else
typedef float8 realv;
#endif
typedef int8 intv;
#define VLOAD vload8
#define VSTORE vstore8
#define GATHER(p, i) \
  ((realv)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5], \
           (p)[(i).s6], (p)[(i).s7]))
#elif LANES == 16
#ifdef REAL_DOUBLE
typedef double16 realv;
#else
typedef float16 realv;
#endif
typedef int16 intv;
#define VLOAD vload16
#define VSTORE vstore16
#define GATHER(p, i)                                                                         \
  ((realv)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5],    \
           (p)[(i).s6], (p)[(i).s7], (p)[(i).s8], (p)[(i).s9], (p)[(i).sa], (p)[(i).sb],    \
           (p)[(i).sc], (p)[(i).sd], (p)[(i).se], (p)[(i).sf]))
#else
#error "LANES must be 8 or 16"
#endif

#define LOAD3(p, i) vload3((i), (p))
#if LANES == 8
#define LANE_IDS ((intv)(0, 1, 2, 3, 4, 5, 6, 7))
#else
#define LANE_IDS ((intv)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#endif
// Comparison results of intv (0 or -1) as reals.
#ifdef REAL_DOUBLE
#define convert_realv(x) CONVERT_D(x)
#else
#define convert_realv(x) CONVERT_F(x)
#endif
#if LANES == 8
#define CONVERT_D convert_double8
#define CONVERT_F convert_float8
#else
#define CONVERT_D convert_double16
#define CONVERT_F convert_float16
#endif

// 3-vectors of LANES faces each.
typedef struct {
  realv x, y, z;
} v3;
// Vertices i (one per lane) of a row-major n x 3 array.
inline v3 v3_gather(global const real* p, intv i) {
  const intv i3 = i * 3;
  v3 r = {GATHER(p, i3), GATHER(p, i3 + 1), GATHER(p, i3 + 2)};
  return r;
}
inline v3 v3_make(realv x, realv y, realv z) {
  v3 r = {x, y, z};
  return r;
}
inline v3 add(v3 a, v3 b) { return v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
inline v3 sub(v3 a, v3 b) { return v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
inline v3 scale(realv s, v3 a) { return v3_make(s * a.x, s * a.y, s * a.z); }
inline v3 axpy(realv s, v3 a, v3 b) { return v3_make(s * a.x + b.x, s * a.y + b.y, s * a.z + b.z); }
inline realv dot3(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline v3 cross3(v3 a, v3 b) {
  return v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
// Offset of (segment s, face f, row r) in an array of R rows per face, blocked by LANES faces.
#define BLOCKED(s, f, r, R, nF) \
  ((((size_t)(s) * ((nF) / LANES) + (size_t)((f) / LANES)) * (R) + (r)) * LANES + (f) % LANES)
// Stores the three components of a into rows r, r+1, r+2 of face block fb (R rows per face).
inline void v3_store_rows(v3 a, global real* p, int s, int fb, int r, int R, int nF) {
  global real* q = p + BLOCKED(s, fb * LANES, r, R, nF);
  VSTORE(a.x, 0, q);
  VSTORE(a.y, 0, q + LANES);
  VSTORE(a.z, 0, q + 2 * LANES);
}

// Difference x_j - x_i of two vertices. In fp32 every input is split on the host into
// hi = (float)x and lo = (float)(x - hi), so differences of nearby vertices keep full float
// precision (edges of a body are ~1e-2 of its coordinates; smooth fields cancel even more).
#ifdef REAL_DOUBLE
#define DIFF(p, plo, j, i) sub(v3_gather(p, j), v3_gather(p, i))
#else
#define DIFF(p, plo, j, i) \
  add(sub(v3_gather(p, j), v3_gather(p, i)), sub(v3_gather(plo, j), v3_gather(plo, i)))
#endif

// Pass 1. area[s][f]; corner_w[s][f][3c+k] (blocked) = component k of face f's contribution to (W h)
// at its corner c. One work-item: faces LANES*fb .. LANES*fb + LANES-1; nF is padded.
kernel void h2_face_forward(global const int* restrict faces, global const real* restrict mid,
                            global const real* restrict mid_lo, global const real* restrict del,
                            global const real* restrict del_lo, int nV, int nF,
                            global real* restrict area, global real* restrict corner_w) {
  const int fb = get_global_id(0), s = get_global_id(1);
  const intv i0 = VLOAD(fb, faces), i1 = VLOAD(fb, faces + nF), i2 = VLOAD(fb, faces + 2 * nF);
  const size_t base = (size_t)s * nV * 3;
  global const real* m = mid + base;
  global const real* mlo = mid_lo + base;
  global const real* h = del + base;
  global const real* hlo = del_lo + base;
  const v3 e01 = DIFF(m, mlo, i1, i0), e02 = DIFF(m, mlo, i2, i0), e12 = DIFF(m, mlo, i2, i1);
  const v3 d01 = DIFF(h, hlo, i1, i0), d02 = DIFF(h, hlo, i2, i0), d12 = DIFF(h, hlo, i2, i1);
  const v3 cr = cross3(e01, e02);
  const realv sD = sqrt(dot3(cr, cr));  // |e1×e2| = 2 A
  // cot of the angle at each corner: a·b / |a×b|, a and b the edges leaving the corner.
  const realv cot0 = dot3(e01, e02) / sD;
  const realv cot1 = -dot3(e12, e01) / sD;
  const realv cot2 = dot3(e02, e12) / sD;
  // Edge (i, j) opposite corner k adds ½ cot_k (h_i - h_j) to i and its negative to j.
  const v3 t0 = scale((real)(-0.5) * cot0, d12);  // h1 - h2
  const v3 t1 = scale((real)0.5 * cot1, d02);     // h2 - h0
  const v3 t2 = scale((real)(-0.5) * cot2, d01);  // h0 - h1
  VSTORE((real)0.5 * sD, fb, area + (size_t)s * nF);
  v3_store_rows(sub(t2, t1), corner_w, s, fb, 0, 9, nF);
  v3_store_rows(sub(t0, t2), corner_w, s, fb, 3, 9, nF);
  v3_store_rows(sub(t1, t0), corner_w, s, fb, 6, 9, nF);
}

// Pass 2. Per vertex v and segment s: M = Σ A_f/3, z = (W h)_v;
// vert_energy[s][k][v] = (M |h|², |z|²/M)[k] (unweighted a0 and a2 terms);
// vert_adj[s][k][v] = (zb (3), Mb, hb_mass (3), 0)[k]: adjoints of a0 M|h|² + a2 |z|²/M.
// One work-item: vertices LANES*vb .. LANES*vb + LANES-1 (nVp is nV padded); the incidence is
// in ELL form, ell[k][v] = 3 f + c for k < valence(v), else -1 (K = the largest valence).
kernel void h2_vertex_adjoint(global const int* restrict ell, int K,
                              global const real* restrict del, global const real* restrict area,
                              global const real* restrict corner_w, int nV, int nVp, int nF,
                              real a0, real a2, global real* restrict vert_energy,
                              global real* restrict vert_adj) {
  const int vb = get_global_id(0), s = get_global_id(1);
  realv M = 0, zx = 0, zy = 0, zz = 0;
  global const real* A = area + (size_t)s * nF;
  const intv sblock = (intv)(s * (nF / LANES));
  for (int k = 0; k < K; ++k) {
    const intv fc = VLOAD(vb, ell + (size_t)k * nVp);
    const realv keep = convert_realv(fc >= 0) * (real)(-1);  // -1 (true) -> 1
    const intv fcc = max(fc, (intv)0);
    const intv f = fcc / 3, c = fcc - 3 * f;
    M += keep * GATHER(A, f);
    // BLOCKED(s, f, 3c, 9, nF) with vector f and c.
    const intv w = ((sblock + f / LANES) * 9 + 3 * c) * LANES + f % LANES;
    zx += keep * GATHER(corner_w, w);
    zy += keep * GATHER(corner_w, w + LANES);
    zz += keep * GATHER(corner_w, w + 2 * LANES);
  }
  M /= (real)3;
  // Padded lanes read the last vertex; their results are never used.
  const intv v = min((intv)(vb * LANES) + LANE_IDS, (intv)(nV - 1));
  const v3 h = v3_gather(del + (size_t)s * nV * 3, v);
  // Unreferenced vertices (M = 0) have no stiffness either: they contribute nothing.
  const realv invM = select((realv)0, (real)1 / M, M > (real)0);
  const realv z2 = zx * zx + zy * zy + zz * zz, h2 = dot3(h, h);
  global real* ve = vert_energy + (size_t)s * 2 * nVp;
  VSTORE(M * h2, vb, ve);
  VSTORE(z2 * invM, vb, ve + nVp);
  global real* adj = vert_adj + (size_t)s * 8 * nVp;
  const realv zs = (real)2 * a2 * invM;
  VSTORE(zs * zx, vb, adj);
  VSTORE(zs * zy, vb, adj + nVp);
  VSTORE(zs * zz, vb, adj + 2 * nVp);
  VSTORE(-a2 * z2 * invM * invM + a0 * h2, vb, adj + 3 * nVp);
  const realv hs = (real)2 * a0 * M;
  VSTORE(hs * h.x, vb, adj + 4 * nVp);
  VSTORE(hs * h.y, vb, adj + 5 * nVp);
  VSTORE(hs * h.z, vb, adj + 6 * nVp);
}

// Pass 3. face_energy[s][k][f] = A·(shear, stretch, bending, rotation)[k] (unweighted);
// with want_grad, corner_grad[s][f][6c+k] (blocked) = (qb (3), hb (3))[k]: the face's part of ∂G/∂q and
// ∂G/∂h at corner c (face terms with weights a1..d1, plus the adjoint of the masses and
// cotangents driven by vert_adj).
inline void face_backward(global const int* restrict faces, global const real* restrict mid,
                          global const real* restrict mid_lo, global const real* restrict del,
                          global const real* restrict del_lo,
                          global const real* restrict vert_adj, int nV, int nVp, int nF,
                          real a1, real b1, real c1, real d1, const bool want_grad,
                          global real* restrict face_energy, global real* restrict corner_grad) {
  const int fb = get_global_id(0), s = get_global_id(1);
  const intv idx0 = VLOAD(fb, faces), idx1 = VLOAD(fb, faces + nF),
             idx2 = VLOAD(fb, faces + 2 * nF);
  const size_t base = (size_t)s * nV * 3;
  global const real* m = mid + base;
  global const real* mlo = mid_lo + base;
  global const real* h = del + base;
  global const real* hlo = del_lo + base;
  // Everything depends on differences only: edges e1 = q1-q0, e2 = q2-q0, e12 = q2-q1 and
  // the same for h.
  const v3 e1 = DIFF(m, mlo, idx1, idx0), e2 = DIFF(m, mlo, idx2, idx0);
  const v3 e12 = DIFF(m, mlo, idx2, idx1);
  const v3 d1v = DIFF(h, hlo, idx1, idx0), d2v = DIFF(h, hlo, idx2, idx0);
  const v3 d12 = DIFF(h, hlo, idx2, idx1);
  const realv g11 = dot3(e1, e1), g12 = dot3(e1, e2), g22 = dot3(e2, e2);
  const v3 c = cross3(e1, e2);
  const realv D = dot3(c, c), sD = sqrt(D);
  // X = αᵀξ: X_ab = e_a·d_b; symmetric part (x11, y; y, x22), antisymmetric part w.
  const realv x11 = dot3(e1, d1v), X12 = dot3(e1, d2v), X21 = dot3(e2, d1v);
  const realv x22 = dot3(e2, d2v);
  const realv y = (real)0.5 * (X12 + X21), w = (real)0.5 * (X12 - X21);
  // N = adj(g) X_s, so g⁻¹ X_s = N / D.
  const realv N11 = g22 * x11 - g12 * y, N12 = g22 * y - g12 * x22;
  const realv N21 = g11 * y - g12 * x11, N22 = g11 * x22 - g12 * y;
  const realv trN = N11 + N22;
  const realv trN2 = N11 * N11 + (real)2 * N12 * N21 + N22 * N22;
  const realv cu1 = dot3(c, d1v), cu2 = dot3(c, d2v);
  const realv Pb = g22 * cu1 * cu1 - (real)2 * g12 * cu1 * cu2 + g11 * cu2 * cu2;
  const realv inv = (real)0.5 / (D * sD);  // A·density = ½ Q D^{-3/2}
  const realv shear_q = trN2 - (real)0.5 * trN * trN, stretch_q = (real)0.5 * trN * trN;
  global real* fe = face_energy + (size_t)s * 4 * nF;
  VSTORE(inv * shear_q, fb, fe);
  VSTORE(inv * stretch_q, fb, fe + nF);
  VSTORE(inv * Pb, fb, fe + 2 * nF);
  VSTORE(w * w / sD, fb, fe + 3 * nF);
  if (!want_grad) return;

  const realv Q = a1 * shear_q + b1 * stretch_q + c1 * Pb + d1 * (real)2 * w * w * D;
  const realv Qb = inv;
  realv Db = (real)(-1.5) * Q * inv / D + Qb * (real)2 * d1 * w * w;
  const realv wb = Qb * (real)4 * d1 * w * D;
  const realv N11b = Qb * ((real)2 * a1 * N11 + (b1 - a1) * trN);
  const realv N22b = Qb * ((real)2 * a1 * N22 + (b1 - a1) * trN);
  const realv N12b = Qb * (real)2 * a1 * N21, N21b = Qb * (real)2 * a1 * N12;
  const realv g11b = N21b * y + N22b * x22 + Qb * c1 * cu2 * cu2;
  const realv g12b = -(N11b * y + N12b * x22 + N21b * x11 + N22b * y) -
                     (real)2 * Qb * c1 * cu1 * cu2;
  const realv g22b = N11b * x11 + N12b * y + Qb * c1 * cu1 * cu1;
  const realv x11b = N11b * g22 - N21b * g12;
  const realv yb = -N11b * g12 + N12b * g22 + N21b * g11 - N22b * g12;
  const realv x22b = -N12b * g12 + N22b * g11;
  const realv cu1b = Qb * (real)2 * c1 * (g22 * cu1 - g12 * cu2);
  const realv cu2b = Qb * (real)2 * c1 * (g11 * cu2 - g12 * cu1);
  const realv X12b = (real)0.5 * (yb + wb), X21b = (real)0.5 * (yb - wb);

  // Adjoint of the masses (A = sD/2 to each corner's M) and cotangents (cot_k = dot_k / sD).
  // vert_adj[s][k][v] = (zb (3), Mb, ...)[k].
  global const real* ax = vert_adj + (size_t)s * 8 * nVp;
  global const real* ay = ax + nVp;
  global const real* az = ax + 2 * nVp;
  global const real* am = ax + 3 * nVp;
  const v3 zb0 = v3_make(GATHER(ax, idx0), GATHER(ay, idx0), GATHER(az, idx0));
  const v3 zb1 = v3_make(GATHER(ax, idx1), GATHER(ay, idx1), GATHER(az, idx1));
  const v3 zb2 = v3_make(GATHER(ax, idx2), GATHER(ay, idx2), GATHER(az, idx2));
  const realv Ab = (GATHER(am, idx0) + GATHER(am, idx1) + GATHER(am, idx2)) / (real)3;
  realv sb = (real)0.5 * Ab;
  // Corner 0 (edges a = e1, b = e2; opposite edge (1, 2)).
  const realv cot0 = dot3(e1, e2) / sD;
  const v3 dz0 = sub(zb1, zb2);
  const realv cotb0 = (real)(-0.5) * dot3(d12, dz0);  // h1 - h2 = -d12
  // Corner 1 (a = q2 - q1 = e12, b = q0 - q1 = -e1; opposite edge (2, 0)).
  const realv cot1 = -dot3(e12, e1) / sD;
  const v3 dz1 = sub(zb2, zb0);
  const realv cotb1 = (real)0.5 * dot3(d2v, dz1);  // h2 - h0
  // Corner 2 (a = q0 - q2 = -e2, b = q1 - q2 = -e12; opposite edge (0, 1)).
  const realv cot2 = dot3(e2, e12) / sD;
  const v3 dz2 = sub(zb0, zb1);
  const realv cotb2 = (real)(-0.5) * dot3(d1v, dz2);  // h0 - h1
  sb -= (cotb0 * cot0 + cotb1 * cot1 + cotb2 * cot2) / sD;
  const realv dotb0 = cotb0 / sD, dotb1 = cotb1 / sD, dotb2 = cotb2 / sD;
  // h: edge (i, j) adds ½ cot (h_i - h_j) to z_i and its negative to z_j.
  v3 hb0 = sub(scale((real)0.5 * cot2, dz2), scale((real)0.5 * cot1, dz1));
  v3 hb1 = sub(scale((real)0.5 * cot0, dz0), scale((real)0.5 * cot2, dz2));
  v3 hb2 = sub(scale((real)0.5 * cot1, dz1), scale((real)0.5 * cot0, dz0));
  // q: corner k with edges a, b: q_i += dotb b, q_j += dotb a, q_k -= dotb (a + b).
  //   corner 0: i=1, j=2, a=e1, b=e2;  corner 1: i=2, j=0, a=e12, b=-e1;
  //   corner 2: i=0, j=1, a=-e2, b=-e12.
  v3 qb0 = add(scale(-dotb0, add(e1, e2)), scale(dotb1 - dotb2, e12));
  v3 qb1 = add(add(scale(dotb0, e2), scale(-dotb1, sub(e12, e1))), scale(-dotb2, e2));
  v3 qb2 = add(add(scale(dotb0, e1), scale(-dotb1, e1)), scale(dotb2, add(e2, e12)));
  Db += sb / ((real)2 * sD);

  const v3 cb = axpy(cu1b, d1v, axpy(cu2b, d2v, scale((real)2 * Db, c)));  // D = c·c
  const v3 e1b =
      add(axpy((real)2 * g11b, e1, axpy(g12b, e2, axpy(x11b, d1v, scale(X12b, d2v)))),
          cross3(e2, cb));
  const v3 e2b =
      add(axpy(g12b, e1, axpy((real)2 * g22b, e2, axpy(X21b, d1v, scale(x22b, d2v)))),
          cross3(cb, e1));
  const v3 d1b = axpy(x11b, e1, axpy(X21b, e2, scale(cu1b, c)));
  const v3 d2b = axpy(X12b, e1, axpy(x22b, e2, scale(cu2b, c)));
  qb1 = add(qb1, e1b);
  qb2 = add(qb2, e2b);
  qb0 = sub(qb0, add(e1b, e2b));
  hb1 = add(hb1, d1b);
  hb2 = add(hb2, d2b);
  hb0 = sub(hb0, add(d1b, d2b));
  v3_store_rows(qb0, corner_grad, s, fb, 0, 18, nF);
  v3_store_rows(hb0, corner_grad, s, fb, 3, 18, nF);
  v3_store_rows(qb1, corner_grad, s, fb, 6, 18, nF);
  v3_store_rows(hb1, corner_grad, s, fb, 9, 18, nF);
  v3_store_rows(qb2, corner_grad, s, fb, 12, 18, nF);
  v3_store_rows(hb2, corner_grad, s, fb, 15, 18, nF);
}

// Pass 3 without gradient: the four face terms only.
kernel void h2_face_energy(global const int* restrict faces, global const real* restrict mid,
                           global const real* restrict mid_lo, global const real* restrict del,
                           global const real* restrict del_lo,
                           global const real* restrict vert_adj, int nV, int nVp, int nF,
                           real a1, real b1, real c1, real d1, global real* restrict face_energy,
                           global real* restrict corner_grad) {
  face_backward(faces, mid, mid_lo, del, del_lo, vert_adj, nV, nVp, nF, a1, b1, c1, d1, false,
                face_energy, corner_grad);
}

kernel void h2_face_backward(global const int* restrict faces, global const real* restrict mid,
                             global const real* restrict mid_lo, global const real* restrict del,
                             global const real* restrict del_lo,
                             global const real* restrict vert_adj, int nV, int nVp, int nF,
                             real a1, real b1, real c1, real d1,
                             global real* restrict face_energy,
                             global real* restrict corner_grad) {
  face_backward(faces, mid, mid_lo, del, del_lo, vert_adj, nV, nVp, nF, a1, b1, c1, d1, true,
                face_energy, corner_grad);
}

// Per-segment gradients: out[s][k][v] = (∂G/∂q (3), ∂G/∂h (3))[k] of G_{m_s}(Δ_s, Δ_s): the
// sum over the incidence list (ELL, as in pass 2) of v of the per-corner (qb, hb), plus the
// vertex's own mass-term hb. LANES vertices per work-item.
kernel void h2_gather_segments(global const int* restrict ell, int K,
                               global const real* restrict corner_grad,
                               global const real* restrict vert_adj, int nVp, int nF,
                               global real* restrict out) {
  const int vb = get_global_id(0), s = get_global_id(1);
  realv g[6] = {(realv)0, (realv)0, (realv)0, (realv)0, (realv)0, (realv)0};
  const intv sblock = (intv)(s * (nF / LANES));
  for (int k = 0; k < K; ++k) {
    const intv fc = VLOAD(vb, ell + (size_t)k * nVp);
    const realv keep = convert_realv(fc >= 0) * (real)(-1);
    const intv fcc = max(fc, (intv)0);
    const intv f = fcc / 3, c = fcc - 3 * f;
    const intv o = ((sblock + f / LANES) * 18 + 6 * c) * LANES + f % LANES;
    for (int j = 0; j < 6; ++j) g[j] += keep * GATHER(corner_grad, o + j * LANES);
  }
  global const real* adj = vert_adj + (size_t)s * 8 * nVp;
  global real* dst = out + (size_t)s * 6 * nVp;
  for (int j = 0; j < 3; ++j) {
    VSTORE(g[j], vb, dst + j * nVp);
    VSTORE(g[3 + j] + VLOAD(vb, adj + (4 + j) * nVp), vb, dst + (3 + j) * nVp);
  }
}

// Path gradient from the per-segment gradients seg[s][k][v] = (qb, hb)[k]: for q_i, segment
// i-1 (m = (q_{i-1}+q_i)/2, Δ = q_i - q_{i-1}) contributes ½ qb + hb and segment i contributes
// ½ qb - hb; all times N-1. grad[i][v][3].
kernel void h2_combine_path(global const real* restrict seg, int nV, int nVp, int N,
                            global real* restrict grad) {
  const int v = get_global_id(0), i = get_global_id(1);
  if (v >= nV) return;
  real3 g = (real3)(0, 0, 0);
  if (i >= 1) {
    global const real* p = seg + (size_t)(i - 1) * 6 * nVp + v;
    g += (real)0.5 * (real3)(p[0], p[nVp], p[2 * nVp]) +
         (real3)(p[3 * nVp], p[4 * nVp], p[5 * nVp]);
  }
  if (i <= N - 2) {
    global const real* p = seg + (size_t)i * 6 * nVp + v;
    g += (real)0.5 * (real3)(p[0], p[nVp], p[2 * nVp]) -
         (real3)(p[3 * nVp], p[4 * nVp], p[5 * nVp]);
  }
  vstore3((real)(N - 1) * g, 0, grad + ((size_t)i * nV + v) * 3);
}

// out[s][b][col] = Σ_{r in block b} x[s seg_stride + r row_stride + col col_stride] over the
// first `rows` rows, the rows of block b summed in increasing order.
kernel void h2_block_sums(global const real* restrict x, int rows, int seg_stride,
                          int row_stride, int col_stride, int cols, int block, int nblocks,
                          global real* restrict out) {
  const int b = get_global_id(0), s = get_global_id(1);
  if (b >= nblocks) return;
  const int r0 = b * block, r1 = min(rows, r0 + block);
  global const real* xs = x + (size_t)s * seg_stride;
  global real* o = out + ((size_t)s * nblocks + b) * cols;
  for (int col = 0; col < cols; ++col) {
    real acc = 0;
    for (int r = r0; r < r1; ++r) acc += xs[(size_t)r * row_stride + (size_t)col * col_stride];
    o[col] = acc;
  }
}
