// Kernel varifold / current sums, CPU variant (docs/performance.md "Kernels on CPUs (PoCL)"):
// 16 faces i per work-item as float16 lanes, SoA inputs, one source j broadcast at a time,
// local size 1, explicit fma, exp2 with log2(e)/σ² folded into the coordinates. PoCL 3.1 vectorises only the innermost
// loop, which carries reductions it will not reorder; lanes over i side-step that.
//
// Build options: -DJB=<source block size> -DVARIFOLD_CURRENT=<0|1> [-DREAL_DOUBLE=1].
// The per-pair mathematics (shared with varifold_gpu.cl) is in varifold_pair.clh.
// Inputs (host-scaled, see varifold_device.cpp):
//   lanes  6 x npad floats, SoA: c_x c_y c_z (times sqrt(log2 e)/σ), n_x n_y n_z
//   src_a  positive sources, src_b negative sources: float8 (x, y, z, m_x, m_y, m_z,
//          log2(w), 0) in blocks of JB; block b < nblocks_a is src_a[b], else src_b[b-nblocks_a]
//   list   CSR list of source blocks per work-item (truncation), ignored when dense != 0
// Per i-lane and per source block the terms are summed in fp32 (JB of them), then folded
// into double-float accumulators (hi + lo, TwoSum): the row sums keep ~44 bits however many
// blocks, and near a match the cancellation of positive and negative rows stays accurate.
// Outputs are SoA rows of npad floats, reduced on the host in double in a fixed order.

#ifndef JB
#define JB 32
#endif
// Energy terms are summed in fp32 over EB sources at a time before each fold: the fp32
// rounding of these short sums is what limits D near a match (docs/performance.md "Accuracy").
#ifndef EB
#define EB 8
#endif
// -DREAL_DOUBLE=1: the same sums with double terms, 8 faces i per work-item as double8 lanes
// (the same register footprint as float16), plain double accumulators (lo rows stay 0).
#if defined(REAL_DOUBLE) && REAL_DOUBLE
#define VARIFOLD_LANES 8
#define VLOAD vload8
#define VSTORE vstore8
#else
#define VARIFOLD_LANES 16
#define VLOAD vload16
#define VSTORE vstore16
#endif
#define LANES VARIFOLD_LANES

// real, real8, realv (float16 or double8 lanes), exp2_weight, FOLD and the per-pair terms.
#include "varifold_pair.clh"

#define LOAD_LANES(o)                                    \
  const realv cx = VLOAD(0, lanes + 0 * npad + (o)); \
  const realv cy = VLOAD(0, lanes + 1 * npad + (o)); \
  const realv cz = VLOAD(0, lanes + 2 * npad + (o)); \
  const realv nx = VLOAD(0, lanes + 3 * npad + (o)); \
  const realv ny = VLOAD(0, lanes + 4 * npad + (o)); \
  const realv nz = VLOAD(0, lanes + 5 * npad + (o));

// Energy rows: E+_i = Σ_{j∈a} w_j K_ij k_ij and E-_i = Σ_{j∈b} w_j K_ij k_ij.
// out: 4 x npad (E+ hi, E+ lo, E- hi, E- lo).
__kernel void varifold_energy(__global const real* restrict lanes, const int npad,
                              __global const real8* restrict src_a, const int nblocks_a,
                              __global const real8* restrict src_b,
                              __global const int* restrict list_begin,
                              __global const int* restrict list, const int dense, const int nblocks,
                              __global real* restrict out) {
  const int g = get_global_id(0);
  const int o = g * LANES;
  LOAD_LANES(o)
  realv ep_hi = (real)0, ep_lo = (real)0, en_hi = (real)0, en_lo = (real)0;
  const int begin = dense ? 0 : list_begin[g];
  const int end = dense ? nblocks : list_begin[g + 1];
  for (int e = begin; e < end; ++e) {
    const int b = dense ? e : list[e];
    const int positive = b < nblocks_a;
    __global const real8* src = positive ? src_a + b * JB : src_b + (b - nblocks_a) * JB;
    for (int q = 0; q < JB; q += EB) {
      realv acc = (real)0;
      for (int jj = q; jj < q + EB; ++jj) {
        const real8 s = src[jj];
        VARIFOLD_PAIR(s)
        VARIFOLD_ENERGY_TERM(acc)
      }
      VARIFOLD_FOLD_ENERGY(acc)
    }
  }
  VSTORE(ep_hi, 0, out + 0 * npad + o);
  VSTORE(ep_lo, 0, out + 1 * npad + o);
  VSTORE(en_hi, 0, out + 2 * npad + o);
  VSTORE(en_lo, 0, out + 3 * npad + o);
}

// Energy rows and gradient sums, sources a counted +, sources b counted -:
//   G_i = ±Σ_j w_j K_ij k_ij (c_i - x_j)  (scaled coordinates)
//   H_i = ±Σ_j w_j K_ij k'_ij m_j / (2 for the varifold: k' = 2t, the 2 is the host's)
// out: 16 x npad (E+ hi, lo, E- hi, lo, G_x hi, lo, G_y .., G_z .., H_x .., H_y .., H_z ..).
__kernel void varifold_gradient(__global const real* restrict lanes, const int npad,
                                __global const real8* restrict src_a, const int nblocks_a,
                                __global const real8* restrict src_b,
                                __global const int* restrict list_begin,
                                __global const int* restrict list, const int dense,
                                const int nblocks, __global real* restrict out) {
  const int g = get_global_id(0);
  const int o = g * LANES;
  LOAD_LANES(o)
  realv ep_hi = (real)0, ep_lo = (real)0, en_hi = (real)0, en_lo = (real)0;
  realv gx_hi = (real)0, gx_lo = (real)0, gy_hi = (real)0, gy_lo = (real)0, gz_hi = (real)0, gz_lo = (real)0;
  realv hx_hi = (real)0, hx_lo = (real)0, hy_hi = (real)0, hy_lo = (real)0, hz_hi = (real)0, hz_lo = (real)0;
  const int begin = dense ? 0 : list_begin[g];
  const int end = dense ? nblocks : list_begin[g + 1];
  for (int e = begin; e < end; ++e) {
    const int b = dense ? e : list[e];
    const int positive = b < nblocks_a;
    __global const real8* src = positive ? src_a + b * JB : src_b + (b - nblocks_a) * JB;
    realv gx = (real)0, gy = (real)0, gz = (real)0, hx = (real)0, hy = (real)0, hz = (real)0;
    for (int q = 0; q < JB; q += EB) {
      realv acc = (real)0;
      for (int jj = q; jj < q + EB; ++jj) {
        const real8 s = src[jj];
        VARIFOLD_PAIR(s)
        VARIFOLD_GRADIENT_TERMS(s)
      }
      VARIFOLD_FOLD_ENERGY(acc)
    }
    VARIFOLD_FOLD_GRADIENT()
  }
  VSTORE(ep_hi, 0, out + 0 * npad + o);
  VSTORE(ep_lo, 0, out + 1 * npad + o);
  VSTORE(en_hi, 0, out + 2 * npad + o);
  VSTORE(en_lo, 0, out + 3 * npad + o);
  VSTORE(gx_hi, 0, out + 4 * npad + o);
  VSTORE(gx_lo, 0, out + 5 * npad + o);
  VSTORE(gy_hi, 0, out + 6 * npad + o);
  VSTORE(gy_lo, 0, out + 7 * npad + o);
  VSTORE(gz_hi, 0, out + 8 * npad + o);
  VSTORE(gz_lo, 0, out + 9 * npad + o);
  VSTORE(hx_hi, 0, out + 10 * npad + o);
  VSTORE(hx_lo, 0, out + 11 * npad + o);
  VSTORE(hy_hi, 0, out + 12 * npad + o);
  VSTORE(hy_lo, 0, out + 13 * npad + o);
  VSTORE(hz_hi, 0, out + 14 * npad + o);
  VSTORE(hz_lo, 0, out + 15 * npad + o);
}
