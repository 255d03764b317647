// Kernel varifold / current sums, GPU variant: the usual tiled kernel. One face i per
// work-item, work-groups of GROUP faces; each source block (JB sources) is staged in local
// memory by the first JB work-items between barriers, then every work-item sums over it.
// Same inputs, outputs and double-float accumulation as varifold_cpu.cl (see there), with
// one i per lane instead of 16 and lists per work-group.
//
// Build options: -DJB=<source block size> -DGROUP=<work-group size, >= JB>
//                -DVARIFOLD_CURRENT=<0|1> [-DREAL_DOUBLE=1].
// The per-pair mathematics (shared with varifold_cpu.cl) is in varifold_pair.clh.

#ifndef JB
#define JB 32
#endif
#ifndef GROUP
#define GROUP 64
#endif
// Energy terms are summed in fp32 over EB sources at a time before each fold: the fp32
// rounding of these short sums is what limits D near a match (docs/performance.md "Accuracy").
#ifndef EB
#define EB 8
#endif
// One face i per work-item. -DREAL_DOUBLE=1: double terms and plain double accumulators
// (lo rows 0).
#define VARIFOLD_LANES 1

// real, real8, realv (= real), exp2_weight, FOLD and the per-pair terms.
#include "varifold_pair.clh"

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
        VARIFOLD_PAIR(s)
        VARIFOLD_ENERGY_TERM(acc)
      }
      VARIFOLD_FOLD_ENERGY(acc)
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
        VARIFOLD_PAIR(s)
        VARIFOLD_GRADIENT_TERMS(s)
      }
      VARIFOLD_FOLD_ENERGY(acc)
    }
    VARIFOLD_FOLD_GRADIENT()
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
