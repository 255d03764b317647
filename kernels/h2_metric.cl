// Split H2 metric (MATH.md §1-3): G_{m_s}(Δ_s, Δ_s) for S segments at once, its six terms and
// its hand-derived adjoint. Host defines REAL_DOUBLE (fp64) or nothing (fp32).
//
// Layout (all row-major, 3 reals per vertex):
//   mid[s][v][3], del[s][v][3]   foot points m_s and tangent vectors Δ_s
//   faces[f][3], inc_offset[v], inc_corner[...] = 3 f + c (vertex -> corner incidence, sorted)
// Passes (no atomics; every per-vertex sum runs over the incidence list in fixed order):
//   1 h2_face_forward    per (f, s): area and per-corner contributions to (W h)
//   2 h2_vertex_adjoint  per (v, s): M_v, (W h)_v, the a0 and a2 terms, their adjoints
//   3 h2_face_backward   per (f, s): the four face terms and the per-corner gradient with
//                         respect to the foot point (qb) and to the tangent vector (hb)
//   4 h2_gather_path / h2_gather_segments: per-vertex sums of the per-corner gradients
//   5 h2_block_sums: fixed-order partial sums of the energies (finished on the host in double)
#ifdef REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#else
typedef float real;
typedef float3 real3;
#endif

#define LOAD3(p, i) vload3((i), (p))

// Scalar 3-vectors: PoCL 3.1 (LLVM 15) only vectorises a kernel across work-items when its
// body has no vector-typed values, so the face kernels use this struct (scalarised by SROA).
typedef struct {
  real x, y, z;
} v3;
inline v3 v3_load(global const real* p, int i) {
  v3 r = {p[3 * (size_t)i], p[3 * (size_t)i + 1], p[3 * (size_t)i + 2]};
  return r;
}
inline void v3_store(v3 a, int i, global real* restrict p) {
  p[3 * (size_t)i] = a.x;
  p[3 * (size_t)i + 1] = a.y;
  p[3 * (size_t)i + 2] = a.z;
}
inline v3 v3_make(real x, real y, real z) {
  v3 r = {x, y, z};
  return r;
}
inline v3 add(v3 a, v3 b) { return v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
inline v3 sub(v3 a, v3 b) { return v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
inline v3 neg(v3 a) { return v3_make(-a.x, -a.y, -a.z); }
inline v3 scale(real s, v3 a) { return v3_make(s * a.x, s * a.y, s * a.z); }
inline v3 axpy(real s, v3 a, v3 b) { return v3_make(s * a.x + b.x, s * a.y + b.y, s * a.z + b.z); }
inline real dot3(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline v3 cross3(v3 a, v3 b) {
  return v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
#ifdef REAL_DOUBLE
#define DIFFS(p, plo, j, i) sub(v3_load(p, j), v3_load(p, i))
#else
#define DIFFS(p, plo, j, i) \
  add(sub(v3_load(p, j), v3_load(p, i)), sub(v3_load(plo, j), v3_load(plo, i)))
#endif
// Difference x_j - x_i of two vertices. In fp32 every input is split on the host into
// hi = (float)x and lo = (float)(x - hi), so differences of nearby vertices keep full float
// precision (edges of a body are ~1e-2 of its coordinates; smooth fields cancel even more).
#ifdef REAL_DOUBLE
#define DIFF(p, plo, j, i) (LOAD3(p, j) - LOAD3(p, i))
#else
#define DIFF(p, plo, j, i) ((LOAD3(p, j) - LOAD3(p, i)) + (LOAD3(plo, j) - LOAD3(plo, i)))
#endif

// Pass 1. area[s][f]; corner_w[s][f][c][3] = contribution of face f to (W h) at corner c.
kernel void h2_face_forward(global const int* restrict faces, global const real* restrict mid,
                            global const real* restrict mid_lo, global const real* restrict del,
                            global const real* restrict del_lo, int nV, int nF, global real* restrict area,
                            global real* restrict corner_w) {
  // nF is the padded face count (faces past the real ones repeat face 0; their results are
  // never read): no guard, so PoCL can vectorise across work-items.
  const int f = get_global_id(0), s = get_global_id(1);
  const int i0 = faces[3 * f], i1 = faces[3 * f + 1], i2 = faces[3 * f + 2];
  const size_t base = (size_t)s * nV * 3;
  global const real* m = mid + base;
  global const real* mlo = mid_lo + base;
  global const real* h = del + base;
  global const real* hlo = del_lo + base;
  const v3 e01 = DIFFS(m, mlo, i1, i0), e02 = DIFFS(m, mlo, i2, i0), e12 = DIFFS(m, mlo, i2, i1);
  const v3 d01 = DIFFS(h, hlo, i1, i0), d02 = DIFFS(h, hlo, i2, i0), d12 = DIFFS(h, hlo, i2, i1);
  const v3 cr = cross3(e01, e02);
  const real sD = sqrt(dot3(cr, cr));  // |e1×e2| = 2 A
  // cot of the angle at each corner: a·b / |a×b|, a and b the edges leaving the corner.
  const real cot0 = dot3(e01, e02) / sD;
  const real cot1 = -dot3(e12, e01) / sD;
  const real cot2 = dot3(e02, e12) / sD;
  // Edge (i, j) opposite corner k adds ½ cot_k (h_i - h_j) to i and its negative to j.
  const v3 t0 = scale((real)(-0.5) * cot0, d12);  // h1 - h2
  const v3 t1 = scale((real)0.5 * cot1, d02);     // h2 - h0
  const v3 t2 = scale((real)(-0.5) * cot2, d01);  // h0 - h1
  const size_t fs = (size_t)s * nF + f;
  area[fs] = (real)0.5 * sD;
  global real* out = corner_w + 9 * fs;
  v3_store(sub(t2, t1), 0, out);
  v3_store(sub(t0, t2), 1, out);
  v3_store(sub(t1, t0), 2, out);
}

// Pass 2. Per vertex v and segment s: M = Σ A_f/3, z = (W h)_v;
// vert_energy[s][v] = (M |h|², |z|²/M) (unweighted a0 and a2 terms);
// vert_adj[s][v] = (zb (3), Mb, hb_mass (3), 0): adjoints of a0 M|h|² + a2 |z|²/M.
kernel void h2_vertex_adjoint(global const int* restrict inc_offset, global const int* restrict inc_corner,
                              global const real* restrict del, global const real* restrict area,
                              global const real* restrict corner_w, int nV, int nF, real a0, real a2,
                              global real* restrict vert_energy, global real* restrict vert_adj) {
  const int v = get_global_id(0), s = get_global_id(1);
  if (v >= nV) return;
  const int begin = inc_offset[v], end = inc_offset[v + 1];
  const size_t vs = (size_t)s * nV + v;
  real M = 0;
  real3 z = (real3)(0, 0, 0);
  global const real* A = area + (size_t)s * nF;
  global const real* W = corner_w + (size_t)s * nF * 9;
  for (int e = begin; e < end; ++e) {
    const int fc = inc_corner[e];
    M += A[fc / 3];
    z += LOAD3(W, fc);
  }
  M /= (real)3;
  const real3 h = LOAD3(del + (size_t)s * nV * 3, v);
  global real* adj = vert_adj + 8 * vs;
  if (begin == end) {  // unreferenced vertex: no mass, no stiffness, no contribution
    vert_energy[2 * vs] = 0;
    vert_energy[2 * vs + 1] = 0;
    for (int i = 0; i < 8; ++i) adj[i] = 0;
    return;
  }
  const real z2 = dot(z, z), h2 = dot(h, h);
  vert_energy[2 * vs] = M * h2;
  vert_energy[2 * vs + 1] = z2 / M;
  vstore3(((real)2 * a2 / M) * z, 0, adj);
  adj[3] = -a2 * z2 / (M * M) + a0 * h2;
  vstore3(((real)2 * a0 * M) * h, 0, adj + 4);
  adj[7] = 0;
}

// Pass 3. face_energy[s][f] = A·(shear, stretch, bending, rotation) (unweighted);
// with want_grad, corner_grad[s][f][c] = (qb (3), hb (3)): the face's part of ∂G/∂q and
// ∂G/∂h at corner c (face terms with weights a1..d1, plus the adjoint of masses and cotangents
// driven by vert_adj).
inline void face_backward(global const int* restrict faces, global const real* restrict mid,
                          global const real* restrict mid_lo, global const real* restrict del,
                          global const real* restrict del_lo, global const real* restrict vert_adj, int nV,
                          int nF, real a1, real b1, real c1, real d1, const bool want_grad,
                          global real* restrict face_energy, global real* restrict corner_grad) {
  const int f = get_global_id(0), s = get_global_id(1);
  const int idx0 = faces[3 * f], idx1 = faces[3 * f + 1], idx2 = faces[3 * f + 2];
  const size_t base = (size_t)s * nV * 3;
  global const real* m = mid + base;
  global const real* mlo = mid_lo + base;
  global const real* h = del + base;
  global const real* hlo = del_lo + base;
  // Everything depends on differences only: edges e1 = q1-q0, e2 = q2-q0, e12 = q2-q1 and
  // the same for h.
  const v3 e1 = DIFFS(m, mlo, idx1, idx0), e2 = DIFFS(m, mlo, idx2, idx0);
  const v3 e12 = DIFFS(m, mlo, idx2, idx1);
  const v3 d1v = DIFFS(h, hlo, idx1, idx0), d2v = DIFFS(h, hlo, idx2, idx0);
  const v3 d12 = DIFFS(h, hlo, idx2, idx1);
  const real g11 = dot3(e1, e1), g12 = dot3(e1, e2), g22 = dot3(e2, e2);
  const v3 c = cross3(e1, e2);
  const real D = dot3(c, c), sD = sqrt(D);
  // X = αᵀξ: X_ab = e_a·d_b; symmetric part (x11, y; y, x22), antisymmetric part w.
  const real x11 = dot3(e1, d1v), X12 = dot3(e1, d2v), X21 = dot3(e2, d1v), x22 = dot3(e2, d2v);
  const real y = (real)0.5 * (X12 + X21), w = (real)0.5 * (X12 - X21);
  // N = adj(g) X_s, so g⁻¹ X_s = N / D.
  const real N11 = g22 * x11 - g12 * y, N12 = g22 * y - g12 * x22;
  const real N21 = g11 * y - g12 * x11, N22 = g11 * x22 - g12 * y;
  const real trN = N11 + N22;
  const real trN2 = N11 * N11 + (real)2 * N12 * N21 + N22 * N22;
  const real cu1 = dot3(c, d1v), cu2 = dot3(c, d2v);
  const real Pb = g22 * cu1 * cu1 - (real)2 * g12 * cu1 * cu2 + g11 * cu2 * cu2;
  const real inv = (real)0.5 / (D * sD);  // A·density = ½ Q D^{-3/2}
  const real shear_q = trN2 - (real)0.5 * trN * trN, stretch_q = (real)0.5 * trN * trN;
  const size_t fs = (size_t)s * nF + f;
  global real* fe = face_energy + 4 * fs;
  fe[0] = inv * shear_q;
  fe[1] = inv * stretch_q;
  fe[2] = inv * Pb;
  fe[3] = w * w / sD;
  if (!want_grad) return;

  const real Q = a1 * shear_q + b1 * stretch_q + c1 * Pb + d1 * (real)2 * w * w * D;
  const real Qb = inv;
  real Db = (real)(-1.5) * Q * inv / D + Qb * (real)2 * d1 * w * w;
  const real wb = Qb * (real)4 * d1 * w * D;
  const real N11b = Qb * ((real)2 * a1 * N11 + (b1 - a1) * trN);
  const real N22b = Qb * ((real)2 * a1 * N22 + (b1 - a1) * trN);
  const real N12b = Qb * (real)2 * a1 * N21, N21b = Qb * (real)2 * a1 * N12;
  const real g11b = N21b * y + N22b * x22 + Qb * c1 * cu2 * cu2;
  const real g12b = -(N11b * y + N12b * x22 + N21b * x11 + N22b * y) -
                    (real)2 * Qb * c1 * cu1 * cu2;
  const real g22b = N11b * x11 + N12b * y + Qb * c1 * cu1 * cu1;
  const real x11b = N11b * g22 - N21b * g12;
  const real yb = -N11b * g12 + N12b * g22 + N21b * g11 - N22b * g12;
  const real x22b = -N12b * g12 + N22b * g11;
  const real cu1b = Qb * (real)2 * c1 * (g22 * cu1 - g12 * cu2);
  const real cu2b = Qb * (real)2 * c1 * (g11 * cu2 - g12 * cu1);
  const real X12b = (real)0.5 * (yb + wb), X21b = (real)0.5 * (yb - wb);

  // Adjoint of the masses (A = sD/2 to each corner's M) and cotangents (cot_k = dot_k / sD).
  // vert_adj[s][v] = (zb (3), Mb, ...).
  global const real* adj = vert_adj + (size_t)s * nV * 8;
  global const real* a0p = adj + 8 * (size_t)idx0;
  global const real* a1p = adj + 8 * (size_t)idx1;
  global const real* a2p = adj + 8 * (size_t)idx2;
  const v3 zb0 = v3_make(a0p[0], a0p[1], a0p[2]);
  const v3 zb1 = v3_make(a1p[0], a1p[1], a1p[2]);
  const v3 zb2 = v3_make(a2p[0], a2p[1], a2p[2]);
  const real Ab = (a0p[3] + a1p[3] + a2p[3]) / (real)3;
  real sb = (real)0.5 * Ab;
  // Corner 0 (edges a = e1, b = e2; opposite edge (1, 2)).
  const real cot0 = dot3(e1, e2) / sD;
  const v3 dz0 = sub(zb1, zb2);
  const real cotb0 = (real)(-0.5) * dot3(d12, dz0);  // h1 - h2 = -d12
  // Corner 1 (a = q2 - q1 = e12, b = q0 - q1 = -e1; opposite edge (2, 0)).
  const real cot1 = -dot3(e12, e1) / sD;
  const v3 dz1 = sub(zb2, zb0);
  const real cotb1 = (real)0.5 * dot3(d2v, dz1);  // h2 - h0
  // Corner 2 (a = q0 - q2 = -e2, b = q1 - q2 = -e12; opposite edge (0, 1)).
  const real cot2 = dot3(e2, e12) / sD;
  const v3 dz2 = sub(zb0, zb1);
  const real cotb2 = (real)(-0.5) * dot3(d1v, dz2);  // h0 - h1
  sb -= (cotb0 * cot0 + cotb1 * cot1 + cotb2 * cot2) / sD;
  const real dotb0 = cotb0 / sD, dotb1 = cotb1 / sD, dotb2 = cotb2 / sD;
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
  const v3 e1b = add(axpy((real)2 * g11b, e1, axpy(g12b, e2, axpy(x11b, d1v, scale(X12b, d2v)))),
                     cross3(e2, cb));
  const v3 e2b = add(axpy(g12b, e1, axpy((real)2 * g22b, e2, axpy(X21b, d1v, scale(x22b, d2v)))),
                     cross3(cb, e1));
  const v3 d1b = axpy(x11b, e1, axpy(X21b, e2, scale(cu1b, c)));
  const v3 d2b = axpy(X12b, e1, axpy(x22b, e2, scale(cu2b, c)));
  qb1 = add(qb1, e1b);
  qb2 = add(qb2, e2b);
  qb0 = sub(qb0, add(e1b, e2b));
  hb1 = add(hb1, d1b);
  hb2 = add(hb2, d2b);
  hb0 = sub(hb0, add(d1b, d2b));
  global real* out = corner_grad + 18 * fs;
  v3_store(qb0, 0, out);
  v3_store(hb0, 1, out);
  v3_store(qb1, 2, out);
  v3_store(hb1, 3, out);
  v3_store(qb2, 4, out);
  v3_store(hb2, 5, out);
}

// Pass 3 without gradient: the four face terms only.
kernel void h2_face_energy(global const int* restrict faces, global const real* restrict mid,
                           global const real* restrict mid_lo, global const real* restrict del,
                           global const real* restrict del_lo, global const real* restrict vert_adj, int nV,
                           int nF, real a1, real b1, real c1, real d1,
                           global real* restrict face_energy, global real* restrict corner_grad) {
  face_backward(faces, mid, mid_lo, del, del_lo, vert_adj, nV, nF, a1, b1, c1, d1, false,
                face_energy, corner_grad);
}

kernel void h2_face_backward(global const int* restrict faces, global const real* restrict mid,
                             global const real* restrict mid_lo, global const real* restrict del,
                             global const real* restrict del_lo, global const real* restrict vert_adj, int nV,
                             int nF, real a1, real b1, real c1, real d1,
                             global real* restrict face_energy, global real* restrict corner_grad) {
  face_backward(faces, mid, mid_lo, del, del_lo, vert_adj, nV, nF, a1, b1, c1, d1, true,
                face_energy, corner_grad);
}

// Sum over the incidence list of vertex v of the per-corner (qb, hb) of segment s, plus the
// vertex's own mass-term hb.
inline void gather_segment(global const int* restrict inc_offset, global const int* restrict inc_corner,
                           global const real* restrict corner_grad, global const real* restrict vert_adj, int nV,
                           int nF, int v, int s, real3* qb, real3* hb) {
  global const real* G = corner_grad + (size_t)s * nF * 18;
  real3 a = (real3)(0, 0, 0), b = a;
  const int end = inc_offset[v + 1];
  for (int e = inc_offset[v]; e < end; ++e) {
    const int fc = inc_corner[e];
    a += vload3(2 * fc, G);
    b += vload3(2 * fc + 1, G);
  }
  *qb = a;
  *hb = b + vload3(0, vert_adj + ((size_t)s * nV + v) * 8 + 4);
}

// Path gradient: for q_i, segment i-1 (m = (q_{i-1}+q_i)/2, Δ = q_i - q_{i-1}) contributes
// ½ qb + hb and segment i contributes ½ qb - hb; all times N-1. grad[i][v][3].
kernel void h2_gather_path(global const int* restrict inc_offset, global const int* restrict inc_corner,
                           global const real* restrict corner_grad, global const real* restrict vert_adj, int nV,
                           int nF, int N, global real* restrict grad) {
  const int v = get_global_id(0), i = get_global_id(1);
  if (v >= nV) return;
  real3 g = (real3)(0, 0, 0), qb, hb;
  if (i >= 1) {
    gather_segment(inc_offset, inc_corner, corner_grad, vert_adj, nV, nF, v, i - 1, &qb, &hb);
    g += (real)0.5 * qb + hb;
  }
  if (i <= N - 2) {
    gather_segment(inc_offset, inc_corner, corner_grad, vert_adj, nV, nF, v, i, &qb, &hb);
    g += (real)0.5 * qb - hb;
  }
  vstore3((real)(N - 1) * g, 0, grad + ((size_t)i * nV + v) * 3);
}

// Per-segment gradients: out[s][v] = (∂G/∂q (3), ∂G/∂h (3)) of G_{m_s}(Δ_s, Δ_s).
kernel void h2_gather_segments(global const int* restrict inc_offset, global const int* restrict inc_corner,
                               global const real* restrict corner_grad, global const real* restrict vert_adj,
                               int nV, int nF, global real* restrict out) {
  const int v = get_global_id(0), s = get_global_id(1);
  if (v >= nV) return;
  real3 qb, hb;
  gather_segment(inc_offset, inc_corner, corner_grad, vert_adj, nV, nF, v, s, &qb, &hb);
  global real* o = out + ((size_t)s * nV + v) * 6;
  vstore3(qb, 0, o);
  vstore3(hb, 1, o);
}

// out[s][b][col] = Σ_{r in block b} x[s][r][col] over the first `rows` rows of each segment
// (segments `stride` rows apart), rows of block b summed in increasing order.
kernel void h2_block_sums(global const real* restrict x, int rows, int stride, int cols, int block,
                          int nblocks, global real* restrict out) {
  const int b = get_global_id(0), s = get_global_id(1);
  if (b >= nblocks) return;
  const int r0 = b * block, r1 = min(rows, r0 + block);
  global const real* xs = x + (size_t)s * stride * cols;
  global real* o = out + ((size_t)s * nblocks + b) * cols;
  for (int col = 0; col < cols; ++col) {
    real acc = 0;
    for (int r = r0; r < r1; ++r) acc += xs[(size_t)r * cols + col];
    o[col] = acc;
  }
}
