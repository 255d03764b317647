#include <algorithm>
#include <numeric>
#include <thread>
#include <cstring>

#include "varifold/varifold_detail.hpp"

namespace baresa::varifold_detail {

namespace {

// A point with its index, contiguous in 16 bytes: the bisection permutes these in place
// (cache-friendly, unlike an index array into the points). Float coordinates: the order
// only needs to be spatially coherent, and it still depends on the input only.
struct Keyed {
  float p[3];
  int index;
};

void bisect(std::vector<Keyed>& k, int lo0, int hi0, int align) {
  std::vector<std::pair<int, int>> stack{{lo0, hi0}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    if (hi - lo <= align) continue;
    float bmin[3], bmax[3];
    for (int a = 0; a < 3; ++a) bmin[a] = bmax[a] = k[static_cast<size_t>(lo)].p[a];
    for (int q = lo + 1; q < hi; ++q)
      for (int a = 0; a < 3; ++a) {
        bmin[a] = std::min(bmin[a], k[static_cast<size_t>(q)].p[a]);
        bmax[a] = std::max(bmax[a], k[static_cast<size_t>(q)].p[a]);
      }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (bmax[a] - bmin[a] > bmax[axis] - bmin[axis]) axis = a;
    // Split near the median, at a multiple of align from lo (lo itself is one).
    const int half = (hi - lo) / 2;
    const int mid = lo + ((half + align - 1) / align) * align;
    // Ties broken by index: the order depends on the input only.
    std::nth_element(k.begin() + lo, k.begin() + mid, k.begin() + hi,
                     [axis](const Keyed& a, const Keyed& b) {
                       return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.index < b.index);
                     });
    stack.emplace_back(lo, mid);
    stack.emplace_back(mid, hi);
  }
}

}  // namespace

std::vector<int> bisection_order(const FacePoints& points, int align) {
  const int n = static_cast<int>(points.rows());
  std::vector<Keyed> k(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    k[static_cast<size_t>(i)] = Keyed{{static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1)),
                                       static_cast<float>(points(i, 2))},
                                      i};
  // The first split here, then its halves on two threads (each a deterministic function of
  // its range: the result does not depend on the threads).
  if (n > 4 * align && n >= 4096) {
    std::vector<Keyed> tmp;
    // One level by hand: same rule as bisect().
    float bmin[3], bmax[3];
    for (int a = 0; a < 3; ++a) bmin[a] = bmax[a] = k[0].p[a];
    for (const Keyed& q : k)
      for (int a = 0; a < 3; ++a) bmin[a] = std::min(bmin[a], q.p[a]), bmax[a] = std::max(bmax[a], q.p[a]);
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (bmax[a] - bmin[a] > bmax[axis] - bmin[axis]) axis = a;
    const int mid = ((n / 2 + align - 1) / align) * align;
    std::nth_element(k.begin(), k.begin() + mid, k.end(), [axis](const Keyed& a, const Keyed& b) {
      return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.index < b.index);
    });
    std::thread other([&] { bisect(k, mid, n, align); });
    bisect(k, 0, mid, align);
    other.join();
  } else {
    bisect(k, 0, n, align);
  }
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = k[static_cast<size_t>(i)].index;
  return order;
}

std::vector<Box> block_boxes(const FacePoints& points, const std::vector<int>& order, int block) {
  const int n = static_cast<int>(order.size());
  const int nb = (n + block - 1) / block;
  std::vector<Box> boxes(static_cast<size_t>(nb));
  for (int b = 0; b < nb; ++b) {
    Box box{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
            Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
    for (int k = b * block; k < std::min(n, (b + 1) * block); ++k) {
      const Eigen::Vector3d p = points.row(order[static_cast<size_t>(k)]);
      box.lo = box.lo.cwiseMin(p);
      box.hi = box.hi.cwiseMax(p);
    }
    boxes[static_cast<size_t>(b)] = box;
  }
  return boxes;
}

namespace {

// A binary tree over consecutive source blocks (index ranges halved): blocks come in
// bisection order, so every range is spatially coherent and its box is tight.
struct Node {
  Box box;
  int lo, hi;         // block range
  int left = -1, right = -1;
};

int build(std::vector<Node>& nodes, const std::vector<Box>& boxes, int lo, int hi) {
  const int id = static_cast<int>(nodes.size());
  nodes.push_back(Node{boxes[static_cast<size_t>(lo)], lo, hi});
  if (hi - lo == 1) return id;
  const int mid = (lo + hi) / 2;
  const int l = build(nodes, boxes, lo, mid);
  const int r = build(nodes, boxes, mid, hi);
  nodes[static_cast<size_t>(id)].left = l;
  nodes[static_cast<size_t>(id)].right = r;
  Box b = nodes[static_cast<size_t>(l)].box;
  b.lo = b.lo.cwiseMin(nodes[static_cast<size_t>(r)].box.lo);
  b.hi = b.hi.cwiseMax(nodes[static_cast<size_t>(r)].box.hi);
  nodes[static_cast<size_t>(id)].box = b;
  return id;
}

}  // namespace

namespace {

// Runs [r_begin, r_end) of kRun i-blocks: for each, the tree is searched once with the run's
// union box, then each i-block filters those candidates (ascending, so its own list stays
// ascending) with a branch-free loop over their boxes in SoA form.
constexpr int kRun = 8;

// Four floats (GCC/Clang vector extension: SSE on x86-64, NEON on ARM, scalar elsewhere);
// -O2 does not vectorise the filter loop by itself.
typedef float V4 __attribute__((vector_size(16)));
typedef int I4 __attribute__((vector_size(16)));
inline V4 splat(float x) { return V4{x, x, x, x}; }
inline V4 load4(const float* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline V4 vmax(V4 a, V4 b) {
  const I4 m = a > b;
  I4 ai, bi;
  std::memcpy(&ai, &a, sizeof a);
  std::memcpy(&bi, &b, sizeof b);
  const I4 r = (m & ai) | (~m & bi);
  V4 out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}
inline V4 vmax0(V4 a) { return vmax(a, splat(0.0f)); }

void list_runs(const std::vector<Node>& nodes, const std::vector<Box>& i_blocks,
               const std::vector<Box>& source_blocks, double cut2, int r_begin, int r_end,
               std::vector<int>& counts, std::vector<int>& out) {
  const int ni = static_cast<int>(i_blocks.size());
  std::vector<int> candidates;
  std::vector<float> soa;  // lo x y z, hi x y z: 6 rows of candidates
  std::vector<float> d2;
  for (int run_index = r_begin; run_index < r_end; ++run_index) {
    const int r0 = run_index * kRun, r1 = std::min(ni, r0 + kRun);
    Box run = i_blocks[static_cast<size_t>(r0)];
    for (int i = r0 + 1; i < r1; ++i) {
      run.lo = run.lo.cwiseMin(i_blocks[static_cast<size_t>(i)].lo);
      run.hi = run.hi.cwiseMax(i_blocks[static_cast<size_t>(i)].hi);
    }
    candidates.clear();
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes[static_cast<size_t>(stack[--top])];
      if (box_distance2(run, node.box) > cut2) continue;
      if (node.left < 0) {
        candidates.push_back(node.lo);
        continue;
      }
      stack[top++] = node.right;  // left first: blocks come out in ascending order
      stack[top++] = node.left;
    }
    // Candidate boxes in float relative to the run's centre (|coordinates| ~ cutoff + run
    // size), padded to groups of 8 far-away boxes: fixed-length inner loops vectorise. The
    // float test keeps a block when its gap is within cutoff + slack, slack far above the
    // float rounding: it never drops a block the exact test keeps.
    const size_t nc = candidates.size(), n8 = (nc + 7) / 8 * 8;
    const Eigen::Vector3d centre = 0.5 * (run.lo + run.hi);
    const double slack = 1e-4 * std::sqrt(cut2) + 1e-6 * (run.hi - run.lo).norm();
    const float cut2f = static_cast<float>((std::sqrt(cut2) + slack) * (std::sqrt(cut2) + slack));
    soa.assign(6 * n8, 1e18f);
    d2.resize(n8);
    for (size_t c = 0; c < nc; ++c) {
      const Box& b = source_blocks[static_cast<size_t>(candidates[c])];
      for (int k = 0; k < 3; ++k) {
        soa[static_cast<size_t>(k) * n8 + c] = static_cast<float>(b.lo[k] - centre[k]);
        soa[static_cast<size_t>(3 + k) * n8 + c] = static_cast<float>(b.hi[k] - centre[k]);
      }
    }
    for (size_t c = nc; c < n8; ++c)
      for (int k = 0; k < 3; ++k) soa[static_cast<size_t>(3 + k) * n8 + c] = 2e18f;
    const float* lx = &soa[0];
    const float* ly = &soa[n8];
    const float* lz = &soa[2 * n8];
    const float* hx = &soa[3 * n8];
    const float* hy = &soa[4 * n8];
    const float* hz = &soa[5 * n8];
    for (int i = r0; i < r1; ++i) {
      const Box& box = i_blocks[static_cast<size_t>(i)];
      const float ax = static_cast<float>(box.lo[0] - centre[0]), bx = static_cast<float>(box.hi[0] - centre[0]);
      const float ay = static_cast<float>(box.lo[1] - centre[1]), by = static_cast<float>(box.hi[1] - centre[1]);
      const float az = static_cast<float>(box.lo[2] - centre[2]), bz = static_cast<float>(box.hi[2] - centre[2]);
      const V4 vax = splat(ax), vbx = splat(bx), vay = splat(ay), vby = splat(by),
               vaz = splat(az), vbz = splat(bz);
      for (size_t c = 0; c < n8; c += 4) {
        const V4 gx = vmax0(vmax(vax - load4(hx + c), load4(lx + c) - vbx));
        const V4 gy = vmax0(vmax(vay - load4(hy + c), load4(ly + c) - vby));
        const V4 gz = vmax0(vmax(vaz - load4(hz + c), load4(lz + c) - vbz));
        const V4 d = gx * gx + gy * gy + gz * gz;
        std::memcpy(&d2[c], &d, sizeof d);
      }
      // Branch-free compaction (about half the candidates pass: a branch would mispredict).
      const size_t base = out.size();
      out.resize(base + nc);
      int* dst = out.data() + base;
      size_t count = 0;
      for (size_t c = 0; c < nc; ++c) {
        dst[count] = candidates[c];
        count += d2[c] <= cut2f ? 1 : 0;
      }
      out.resize(base + count);
      counts[static_cast<size_t>(i)] = static_cast<int>(count);
    }
  }
}

}  // namespace

InteractionList interaction_list(const std::vector<Box>& i_blocks,
                                 const std::vector<Box>& source_blocks, double cutoff) {
  // Two threads (plain std::thread, joined: OpenMP's idle workers would spin against the
  // OpenCL runtime's threads), each over one half of the runs; the halves are concatenated,
  // so the list does not depend on the number of threads.
  InteractionList list;
  const int ni = static_cast<int>(i_blocks.size());
  list.begin.assign(static_cast<size_t>(ni) + 1, 0);
  if (source_blocks.empty() || ni == 0) return list;
  std::vector<Node> nodes;
  nodes.reserve(2 * source_blocks.size());
  build(nodes, source_blocks, 0, static_cast<int>(source_blocks.size()));
  const double cut2 = cutoff * cutoff;
  const int runs = (ni + kRun - 1) / kRun;
  std::vector<int> counts(static_cast<size_t>(ni), 0);
  const int parts = runs >= 64 ? 2 : 1;
  std::vector<std::vector<int>> out(static_cast<size_t>(parts));
  std::vector<std::thread> threads;
  for (int t = 1; t < parts; ++t)
    threads.emplace_back([&, t] {
      list_runs(nodes, i_blocks, source_blocks, cut2, runs * t / parts, runs * (t + 1) / parts,
                counts, out[static_cast<size_t>(t)]);
    });
  list_runs(nodes, i_blocks, source_blocks, cut2, 0, runs / parts, counts, out[0]);
  for (auto& th : threads) th.join();
  for (int i = 0; i < ni; ++i)
    list.begin[static_cast<size_t>(i) + 1] = list.begin[static_cast<size_t>(i)] + counts[static_cast<size_t>(i)];
  list.blocks.reserve(static_cast<size_t>(list.begin.back()));
  for (const auto& o : out) list.blocks.insert(list.blocks.end(), o.begin(), o.end());
  return list;
}

}  // namespace baresa::varifold_detail
