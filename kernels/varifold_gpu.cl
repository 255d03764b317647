// Kernel varifold / current sums, GPU variant: the usual tiled kernel. One face i per
// work-item, work-groups of GROUP faces; each source block (JB sources) is staged in local
// memory by the first JB work-items between barriers, then every work-item sums over it.
// Same inputs, outputs and double-float accumulation as varifold_cpu.cl (see there), with
// one i per lane instead of 16 and lists per work-group.
//
// Build options: -DJB=<source block size> -DGROUP=<work-group size, >= JB>
//                -DVARIFOLD_CURRENT=<0|1> [-DREAL_DOUBLE=1].
// The per-pair mathematics (shared with varifold_cpu.cl) is in varifold_pair.clh, the kernels'
// bodies (varifold_energy, varifold_gradient; their outputs) in varifold_sums.clh.

#ifndef GROUP
#define GROUP 64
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

#define VARIFOLD_KERNEL_ATTRIBUTES __attribute__((reqd_work_group_size(GROUP, 1, 1)))
#define VARIFOLD_WORK_ITEM()         \
  __local real8 tile[JB];            \
  const int i = get_global_id(0);    \
  const int lid = get_local_id(0);   \
  const int row = get_group_id(0);   \
  LOAD_LANE(i)
// The first JB work-items stage the block in local memory, between barriers.
#define VARIFOLD_LOAD_BLOCK(b, positive)                                                           \
  barrier(CLK_LOCAL_MEM_FENCE);                                                                    \
  if (lid < JB) tile[lid] = (positive) ? src_a[(b) * JB + lid] : src_b[((b) - nblocks_a) * JB + lid]; \
  barrier(CLK_LOCAL_MEM_FENCE);
#define VARIFOLD_SOURCE(jj) tile[jj]
#define VARIFOLD_STORE_ROW(r, v) out[(r) * npad + i] = v;

// varifold_energy and varifold_gradient.
#define VARIFOLD_GRADIENT 0
#include "varifold_sums.clh"
#define VARIFOLD_GRADIENT 1
#include "varifold_sums.clh"
