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

// 2^x for x <= 0, exactly 0 below 2^-64 (products of tiny weights must never become denormals:
// x86 handles those in microcode, 10x slower; 2^-64 per pair is below any accuracy here). x = n + f
// with |f| <= 1/2, 2^f by a degree-6 polynomial (relative error 2e-9 before fp32 rounding), 2^n
// added to the exponent bits. n comes from the round-to-nearest of x + 1.5·2^23, whose low
// mantissa bits hold n in two's complement (PoCL's rint() costs ~17 instructions instead).
// The same arithmetic in both variants, on every device.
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

#define LOAD_LANES(o)                                    \
  const float16 cx = vload16(0, lanes + 0 * npad + (o)); \
  const float16 cy = vload16(0, lanes + 1 * npad + (o)); \
  const float16 cz = vload16(0, lanes + 2 * npad + (o)); \
  const float16 nx = vload16(0, lanes + 3 * npad + (o)); \
  const float16 ny = vload16(0, lanes + 4 * npad + (o)); \
  const float16 nz = vload16(0, lanes + 5 * npad + (o));

// Energy rows: E+_i = Σ_{j∈a} w_j K_ij k_ij and E-_i = Σ_{j∈b} w_j K_ij k_ij.
// out: 4 x npad (E+ hi, E+ lo, E- hi, E- lo).
__kernel void varifold_energy(__global const float* restrict lanes, const int npad,
                              __global const float8* restrict src_a, const int nblocks_a,
                              __global const float8* restrict src_b,
                              __global const int* restrict list_begin,
                              __global const int* restrict list, const int dense, const int nblocks,
                              __global float* restrict out) {
  const int g = get_global_id(0);
  const int o = g * 16;
  LOAD_LANES(o)
  float16 ep_hi = 0.0f, ep_lo = 0.0f, en_hi = 0.0f, en_lo = 0.0f;
  const int begin = dense ? 0 : list_begin[g];
  const int end = dense ? nblocks : list_begin[g + 1];
  for (int e = begin; e < end; ++e) {
    const int b = dense ? e : list[e];
    const int positive = b < nblocks_a;
    __global const float8* src = positive ? src_a + b * JB : src_b + (b - nblocks_a) * JB;
    for (int q = 0; q < JB; q += EB) {
      float16 acc = 0.0f;
      for (int jj = q; jj < q + EB; ++jj) {
        const float8 s = src[jj];
        const float16 dx = cx - s.s0;
        const float16 dy = cy - s.s1;
        const float16 dz = cz - s.s2;
        float16 arg = fma(-dx, dx, (float16)(s.s6));
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const float16 wK = exp2_weight(arg);  // w_j exp(-|c_i - c_j|²/σ²)
        const float16 t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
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
  vstore16(ep_hi, 0, out + 0 * npad + o);
  vstore16(ep_lo, 0, out + 1 * npad + o);
  vstore16(en_hi, 0, out + 2 * npad + o);
  vstore16(en_lo, 0, out + 3 * npad + o);
}

// Energy rows and gradient sums, sources a counted +, sources b counted -:
//   G_i = ±Σ_j w_j K_ij k_ij (c_i - x_j)  (scaled coordinates)
//   H_i = ±Σ_j w_j K_ij k'_ij m_j / (2 for the varifold: k' = 2t, the 2 is the host's)
// out: 16 x npad (E+ hi, lo, E- hi, lo, G_x hi, lo, G_y .., G_z .., H_x .., H_y .., H_z ..).
__kernel void varifold_gradient(__global const float* restrict lanes, const int npad,
                                __global const float8* restrict src_a, const int nblocks_a,
                                __global const float8* restrict src_b,
                                __global const int* restrict list_begin,
                                __global const int* restrict list, const int dense,
                                const int nblocks, __global float* restrict out) {
  const int g = get_global_id(0);
  const int o = g * 16;
  LOAD_LANES(o)
  float16 ep_hi = 0.0f, ep_lo = 0.0f, en_hi = 0.0f, en_lo = 0.0f;
  float16 gx_hi = 0.0f, gx_lo = 0.0f, gy_hi = 0.0f, gy_lo = 0.0f, gz_hi = 0.0f, gz_lo = 0.0f;
  float16 hx_hi = 0.0f, hx_lo = 0.0f, hy_hi = 0.0f, hy_lo = 0.0f, hz_hi = 0.0f, hz_lo = 0.0f;
  const int begin = dense ? 0 : list_begin[g];
  const int end = dense ? nblocks : list_begin[g + 1];
  for (int e = begin; e < end; ++e) {
    const int b = dense ? e : list[e];
    const int positive = b < nblocks_a;
    __global const float8* src = positive ? src_a + b * JB : src_b + (b - nblocks_a) * JB;
    float16 gx = 0.0f, gy = 0.0f, gz = 0.0f, hx = 0.0f, hy = 0.0f, hz = 0.0f;
    for (int q = 0; q < JB; q += EB) {
      float16 acc = 0.0f;
      for (int jj = q; jj < q + EB; ++jj) {
        const float8 s = src[jj];
        const float16 dx = cx - s.s0;
        const float16 dy = cy - s.s1;
        const float16 dz = cz - s.s2;
        float16 arg = fma(-dx, dx, (float16)(s.s6));
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const float16 wK = exp2_weight(arg);
        const float16 t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
#if VARIFOLD_CURRENT
        const float16 kk = wK * t;  // w K k
        const float16 kd = wK;      // w K k'
#else
        const float16 kd = wK * t;  // w K k' / 2
        const float16 kk = kd * t;  // w K k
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
  vstore16(ep_hi, 0, out + 0 * npad + o);
  vstore16(ep_lo, 0, out + 1 * npad + o);
  vstore16(en_hi, 0, out + 2 * npad + o);
  vstore16(en_lo, 0, out + 3 * npad + o);
  vstore16(gx_hi, 0, out + 4 * npad + o);
  vstore16(gx_lo, 0, out + 5 * npad + o);
  vstore16(gy_hi, 0, out + 6 * npad + o);
  vstore16(gy_lo, 0, out + 7 * npad + o);
  vstore16(gz_hi, 0, out + 8 * npad + o);
  vstore16(gz_lo, 0, out + 9 * npad + o);
  vstore16(hx_hi, 0, out + 10 * npad + o);
  vstore16(hx_lo, 0, out + 11 * npad + o);
  vstore16(hy_hi, 0, out + 12 * npad + o);
  vstore16(hy_lo, 0, out + 13 * npad + o);
  vstore16(hz_hi, 0, out + 14 * npad + o);
  vstore16(hz_lo, 0, out + 15 * npad + o);
}
