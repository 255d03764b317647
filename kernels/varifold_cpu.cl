// Kernel varifold / current sums, CPU variant (docs/performance.md "Kernels on CPUs (PoCL)"):
// 16 faces i per work-item as float16 lanes, SoA inputs, one source j broadcast at a time,
// local size 1, explicit fma, exp2 with log2(e)/σ² folded into the coordinates. PoCL 3.1 vectorises only the innermost
// loop, which carries reductions it will not reorder; lanes over i side-step that.
//
// Build options: -DJB=<source block size> -DVARIFOLD_CURRENT=<0|1> [-DREAL_DOUBLE=1].
// The per-pair mathematics (shared with varifold_gpu.cl) is in varifold_pair.clh, the kernels'
// bodies (varifold_energy, varifold_gradient; their outputs) in varifold_sums.clh.
// Inputs (host-scaled, see varifold_device.cpp):
//   lanes  6 x npad floats, SoA: c_x c_y c_z (times sqrt(log2 e)/σ), n_x n_y n_z
//   src_a  positive sources, src_b negative sources: float8 (x, y, z, m_x, m_y, m_z,
//          log2(w), 0) in blocks of JB; block b < nblocks_a is src_a[b], else src_b[b-nblocks_a]
//   list   CSR list of source blocks per work-item (truncation), ignored when dense != 0
// Per i-lane and per source block the terms are summed in fp32 (JB of them), then folded
// into double-float accumulators (hi + lo, TwoSum): the row sums keep ~44 bits however many
// blocks, and near a match the cancellation of positive and negative rows stays accurate.
// Outputs are SoA rows of npad floats, reduced on the host in double in a fixed order.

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

#define VARIFOLD_KERNEL_ATTRIBUTES
#define VARIFOLD_WORK_ITEM()  \
  const int row = get_global_id(0); \
  const int o = row * LANES;        \
  LOAD_LANES(o)
#define VARIFOLD_LOAD_BLOCK(b, positive) \
  __global const real8* src = (positive) ? src_a + (b) * JB : src_b + ((b) - nblocks_a) * JB;
#define VARIFOLD_SOURCE(jj) src[jj]
#define VARIFOLD_STORE_ROW(r, v) VSTORE(v, 0, out + (r) * npad + o);

// varifold_energy and varifold_gradient.
#define VARIFOLD_GRADIENT 0
#include "varifold_sums.clh"
#define VARIFOLD_GRADIENT 1
#include "varifold_sums.clh"
