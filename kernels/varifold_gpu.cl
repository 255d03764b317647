// Kernel varifold / current sums, GPU variant: the usual tiled kernel. One face i per
// work-item, work-groups of GROUP faces; each source block (JB sources) is staged in local
// memory by the first JB work-items between barriers, then every work-item sums over it.
// Same inputs, outputs and double-float accumulation as varifold_cpu.cl (see there), with
// one i per lane instead of 16 and lists per work-group.
//
// Build options: -DJB=<source block size> -DGROUP=<work-group size, >= JB>
//                -DVARIFOLD_CURRENT=<0|1>.

// Only the explicit fma() calls are fused: the same roundings on every device (and TwoSum
// stays exact).
#pragma OPENCL FP_CONTRACT OFF

#ifndef JB
#define JB 32
#endif
#ifndef GROUP
#define GROUP 64
#endif
// Energy terms are summed in fp32 over EB sources at a time before each fold: the fp32
// rounding of these short sums is what limits D near a match (PERFORMANCE.md, Accuracy).
#ifndef EB
#define EB 8
#endif
#ifndef VARIFOLD_CURRENT
#define VARIFOLD_CURRENT 0
#endif
// -DREAL_DOUBLE=1: the same sums with double terms and plain double accumulators (lo rows 0).
#ifndef REAL_DOUBLE
#define REAL_DOUBLE 0
#endif
#if REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double8 real8;
#else
typedef float real;
typedef float8 real8;
#endif

// 2^x for x <= 0, exactly 0 below 2^-64 (products of tiny weights must never become denormals:
// x86 handles those in microcode, 10x slower; 2^-64 per pair is below any accuracy here). x = n + f
// with |f| <= 1/2, 2^f by a degree-6 polynomial (relative error 2e-9 before fp32 rounding), 2^n
// added to the exponent bits. n comes from the round-to-nearest of x + 1.5·2^23, whose low
// mantissa bits hold n in two's complement (PoCL's rint() costs ~17 instructions instead).
// The same arithmetic in both variants, on every device.
#if REAL_DOUBLE
inline real exp2_weight(real x) {
  x = fmax(x, -125.0);
  return x < -64.0 ? 0.0 : exp2(x);
}
#define FOLD(hi, lo, v) \
  { (hi) += (v); }
#else
inline float exp2_weight(float x) {
  const float magic = 12582912.0f;  // 1.5 * 2^23
  x = fmax(x, -125.0f);
  const float shifted = x + magic;
  const float f = x - (shifted - magic);
  float p = fma(f, 1.5353361813e-04f, 1.3398874445e-03f);
  p = fma(p, f, 9.6184373583e-03f);
  p = fma(p, f, 5.5503324710e-02f);
  p = fma(p, f, 2.4022647914e-01f);
  p = fma(p, f, 6.9314720286e-01f);
  p = fma(p, f, 1.0f);
  const float r = as_float(as_int(p) + (as_int(shifted) << 23));
  return select(r, (float)(0.0f), x < -64.0f);
}

#define FOLD(hi, lo, v)                    \
  {                                        \
    const float s_ = (hi) + (v);           \
    const float b_ = s_ - (hi);            \
    (lo) += ((hi) - (s_ - b_)) + ((v)-b_); \
    (hi) = s_;                             \
  }
#endif

#define LOAD_LANE(i)                      \
  const real cx = lanes[0 * npad + (i)]; \
  const real cy = lanes[1 * npad + (i)]; \
  const real cz = lanes[2 * npad + (i)]; \
  const real nx = lanes[3 * npad + (i)]; \
  const real ny = lanes[4 * npad + (i)]; \
  const real nz = lanes[5 * npad + (i)];

#define STAGE_BLOCK()                                                                           \
  const int b = dense ? e : list[e];                                                            \
  const int positive = b < nblocks_a;                                                           \
  barrier(CLK_LOCAL_MEM_FENCE);                                                                 \
  if (lid < JB) tile[lid] = positive ? src_a[b * JB + lid] : src_b[(b - nblocks_a) * JB + lid]; \
  barrier(CLK_LOCAL_MEM_FENCE);

__kernel __attribute__((reqd_work_group_size(GROUP, 1, 1))) void varifold_energy(
    __global const real* restrict lanes, const int npad, __global const real8* restrict src_a,
    const int nblocks_a, __global const real8* restrict src_b,
    __global const int* restrict list_begin, __global const int* restrict list, const int dense,
    const int nblocks, __global real* restrict out) {
  __local real8 tile[JB];
  const int i = get_global_id(0);
  const int lid = get_local_id(0);
  const int grp = get_group_id(0);
  LOAD_LANE(i)
  real ep_hi = (real)0, ep_lo = (real)0, en_hi = (real)0, en_lo = (real)0;
  const int begin = dense ? 0 : list_begin[grp];
  const int end = dense ? nblocks : list_begin[grp + 1];
  for (int e = begin; e < end; ++e) {
    STAGE_BLOCK()
    for (int q = 0; q < JB; q += EB) {
      real acc = (real)0;
      for (int jj = q; jj < q + EB; ++jj) {
        const real8 s = tile[jj];
        const real dx = cx - s.s0, dy = cy - s.s1, dz = cz - s.s2;
        real arg = fma(-dx, dx, s.s6);
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const real wK = exp2_weight(arg);
        const real t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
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
  out[0 * npad + i] = ep_hi;
  out[1 * npad + i] = ep_lo;
  out[2 * npad + i] = en_hi;
  out[3 * npad + i] = en_lo;
}

__kernel __attribute__((reqd_work_group_size(GROUP, 1, 1))) void varifold_gradient(
    __global const real* restrict lanes, const int npad, __global const real8* restrict src_a,
    const int nblocks_a, __global const real8* restrict src_b,
    __global const int* restrict list_begin, __global const int* restrict list, const int dense,
    const int nblocks, __global real* restrict out) {
  __local real8 tile[JB];
  const int i = get_global_id(0);
  const int lid = get_local_id(0);
  const int grp = get_group_id(0);
  LOAD_LANE(i)
  real ep_hi = (real)0, ep_lo = (real)0, en_hi = (real)0, en_lo = (real)0;
  real gx_hi = (real)0, gx_lo = (real)0, gy_hi = (real)0, gy_lo = (real)0, gz_hi = (real)0, gz_lo = (real)0;
  real hx_hi = (real)0, hx_lo = (real)0, hy_hi = (real)0, hy_lo = (real)0, hz_hi = (real)0, hz_lo = (real)0;
  const int begin = dense ? 0 : list_begin[grp];
  const int end = dense ? nblocks : list_begin[grp + 1];
  for (int e = begin; e < end; ++e) {
    STAGE_BLOCK()
    real gx = (real)0, gy = (real)0, gz = (real)0, hx = (real)0, hy = (real)0, hz = (real)0;
    for (int q = 0; q < JB; q += EB) {
      real acc = (real)0;
      for (int jj = q; jj < q + EB; ++jj) {
        const real8 s = tile[jj];
        const real dx = cx - s.s0, dy = cy - s.s1, dz = cz - s.s2;
        real arg = fma(-dx, dx, s.s6);
        arg = fma(-dy, dy, arg);
        arg = fma(-dz, dz, arg);
        const real wK = exp2_weight(arg);
        const real t = fma(nz, s.s5, fma(ny, s.s4, nx * s.s3));
#if VARIFOLD_CURRENT
        const real kk = wK * t;
        const real kd = wK;
#else
        const real kd = wK * t;
        const real kk = kd * t;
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
  out[0 * npad + i] = ep_hi;
  out[1 * npad + i] = ep_lo;
  out[2 * npad + i] = en_hi;
  out[3 * npad + i] = en_lo;
  out[4 * npad + i] = gx_hi;
  out[5 * npad + i] = gx_lo;
  out[6 * npad + i] = gy_hi;
  out[7 * npad + i] = gy_lo;
  out[8 * npad + i] = gz_hi;
  out[9 * npad + i] = gz_lo;
  out[10 * npad + i] = hx_hi;
  out[11 * npad + i] = hx_lo;
  out[12 * npad + i] = hy_hi;
  out[13 * npad + i] = hy_lo;
  out[14 * npad + i] = hz_hi;
  out[15 * npad + i] = hz_lo;
}
