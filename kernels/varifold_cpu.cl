// Kernel varifold / current sums, CPU variant (PERFORMANCE.md): 16 faces i per work-item as
// float16 lanes, SoA inputs, one source j broadcast at a time, local size 1, explicit fma,
// exp2 with log2(e)/σ² folded into the coordinates. PoCL 3.1 vectorises only the innermost
// loop, which carries reductions it will not reorder; lanes over i side-step that.
//
// Build options: -DJB=<source block size> -DVARIFOLD_CURRENT=<0|1>.
// Inputs (host-scaled, see varifold_device.cpp):
//   lanes  6 x npad floats, SoA: c_x c_y c_z (times sqrt(log2 e)/σ), n_x n_y n_z
//   src_a  positive sources, src_b negative sources: float8 (x, y, z, m_x, m_y, m_z,
//          log2(w), 0) in blocks of JB; block b < nblocks_a is src_a[b], else src_b[b-nblocks_a]
//   list   CSR list of source blocks per work-item (truncation), ignored when dense != 0
// Per i-lane and per source block the terms are summed in fp32 (JB of them), then folded
// into double-float accumulators (hi + lo, TwoSum): the row sums keep ~44 bits however many
// blocks, and near a match the cancellation of positive and negative rows stays accurate.
// Outputs are SoA rows of npad floats, reduced on the host in double in a fixed order.

// Only the explicit fma() calls are fused: the same roundings on every device (and TwoSum
// stays exact).
#pragma OPENCL FP_CONTRACT OFF

#ifndef JB
#define JB 32
#endif
// Energy terms are summed in fp32 over EB sources at a time before each fold: the fp32
// rounding of these short sums is what limits D near a match (PERFORMANCE.md, Accuracy).
#ifndef EB
#define EB 8
#endif
#ifndef VARIFOLD_CURRENT
#define VARIFOLD_CURRENT 0
#endif
// -DREAL_DOUBLE=1: the same sums with double terms, 8 faces i per work-item as double8 lanes
// (the same register footprint as float16), plain double accumulators (lo rows stay 0).
#ifndef REAL_DOUBLE
#define REAL_DOUBLE 0
#endif
#if REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double8 realv;  // one value per i-lane
typedef double8 real8;  // one source
#define LANES 8
#define VLOAD vload8
#define VSTORE vstore8
#else
typedef float real;
typedef float16 realv;
typedef float8 real8;
#define LANES 16
#define VLOAD vload16
#define VSTORE vstore16
#endif

// 2^x for x <= 0, exactly 0 below 2^-64 (products of tiny weights must never become denormals:
// x86 handles those in microcode, 10x slower; 2^-64 per pair is below any accuracy here). x = n + f
// with |f| <= 1/2, 2^f by a degree-6 polynomial (relative error 2e-9 before fp32 rounding), 2^n
// added to the exponent bits. n comes from the round-to-nearest of x + 1.5·2^23, whose low
// mantissa bits hold n in two's complement (PoCL's rint() costs ~17 instructions instead).
// The same arithmetic in both variants, on every device.
#if REAL_DOUBLE
// Double: the built-in exp2 (correctly rounded to ~1 ulp), with the same clamp to 0.
inline realv exp2_weight(realv x) {
  x = fmax(x, -125.0);
  return select(exp2(x), (realv)(0.0), x < -64.0);
}
#define FOLD(hi, lo, v) \
  { (hi) += (v); }
#else
inline float16 exp2_weight(float16 x) {
  const float magic = 12582912.0f;  // 1.5 * 2^23
  x = fmax(x, -125.0f);
  const float16 shifted = x + magic;
  const float16 f = x - (shifted - magic);
  float16 p = fma(f, 1.5353361813e-04f, 1.3398874445e-03f);
  p = fma(p, f, 9.6184373583e-03f);
  p = fma(p, f, 5.5503324710e-02f);
  p = fma(p, f, 2.4022647914e-01f);
  p = fma(p, f, 6.9314720286e-01f);
  p = fma(p, f, 1.0f);
  const float16 r = as_float16(as_int16(p) + (as_int16(shifted) << 23));
  return select(r, (float16)(0.0f), x < -64.0f);
}

// (hi, lo) += v, exactly up to the rounding of lo (Knuth's TwoSum, no fma involved).
#define FOLD(hi, lo, v)                    \
  {                                        \
    const float16 s_ = (hi) + (v);         \
    const float16 b_ = s_ - (hi);          \
    (lo) += ((hi) - (s_ - b_)) + ((v)-b_); \
    (hi) = s_;                             \
  }
#endif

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
        const realv dx = cx - s.s0;
        const realv dy = cy - s.s1;
        const realv dz = cz - s.s2;
        realv arg = fma(-dx, dx, (realv)(s.s6));
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const realv wK = exp2_weight(arg);  // w_j exp(-|c_i - c_j|²/σ²)
        const realv t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
#if VARIFOLD_CURRENT
        acc = fma(wK, t, acc);
#else
        acc = fma(wK, t * t, acc);
#endif
      }
      if (positive) {
        FOLD(ep_hi, ep_lo, acc)
      } else {
        FOLD(en_hi, en_lo, acc)
      }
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
        const realv dx = cx - s.s0;
        const realv dy = cy - s.s1;
        const realv dz = cz - s.s2;
        realv arg = fma(-dx, dx, (realv)(s.s6));
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const realv wK = exp2_weight(arg);
        const realv t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
#if VARIFOLD_CURRENT
        const realv kk = wK * t;  // w K k
        const realv kd = wK;      // w K k'
#else
        const realv kd = wK * t;  // w K k' / 2
        const realv kk = kd * t;  // w K k
#endif
        acc += kk;
        gx = fma(kk, dx, gx);
        gy = fma(kk, dy, gy);
        gz = fma(kk, dz, gz);
        hx = fma(kd, s.s3, hx);
        hy = fma(kd, s.s4, hy);
        hz = fma(kd, s.s5, hz);
      }
      if (positive) {
        FOLD(ep_hi, ep_lo, acc)
      } else {
        FOLD(en_hi, en_lo, acc)
      }
    }
    if (!positive) {
      gx = -gx;
      gy = -gy;
      gz = -gz;
      hx = -hx;
      hy = -hy;
      hz = -hz;
    }
    FOLD(gx_hi, gx_lo, gx)
    FOLD(gy_hi, gy_lo, gy)
    FOLD(gz_hi, gz_lo, gz)
    FOLD(hx_hi, hx_lo, hx)
    FOLD(hy_hi, hy_lo, hy)
    FOLD(hz_hi, hz_lo, hz)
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
