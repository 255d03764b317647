#include <algorithm>
#include <numeric>

#include "varifold/varifold_detail.hpp"

namespace baresa::varifold_detail {

std::vector<int> bisection_order(const FacePoints& points, int align) {
  const int n = static_cast<int>(points.rows());
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::pair<int, int>> stack{{0, n}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    if (hi - lo <= align) continue;
    Eigen::Vector3d bmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d bmax = -bmin;
    for (int k = lo; k < hi; ++k) {
      const Eigen::Vector3d p = points.row(order[static_cast<size_t>(k)]);
      bmin = bmin.cwiseMin(p);
      bmax = bmax.cwiseMax(p);
    }
    int axis = 0;
    (bmax - bmin).maxCoeff(&axis);
    // Split near the median, at a multiple of align from lo (lo itself is one).
    const int half = (hi - lo) / 2;
    const int mid = lo + ((half + align - 1) / align) * align;
    // Ties broken by index: the order depends on the input only.
    std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi,
                     [&](int a, int b) {
                       const double pa = points(a, axis), pb = points(b, axis);
                       return pa < pb || (pa == pb && a < b);
                     });
    stack.emplace_back(lo, mid);
    stack.emplace_back(mid, hi);
  }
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

InteractionList interaction_list(const std::vector<Box>& i_blocks,
                                 const std::vector<Box>& source_blocks, double cutoff) {
  // Serial on purpose: it runs right before the kernels, and OpenMP's idle workers would
  // spin against the OpenCL runtime's threads (measured: ~8 % of a truncated evaluation).
  // Two levels: consecutive i-blocks are spatially coherent (bisection order), so the tree
  // is searched once per run of kRun i-blocks with their union box, and each i-block then
  // filters that candidate list (ascending, so its own list stays ascending).
  constexpr int kRun = 8;
  InteractionList list;
  const int ni = static_cast<int>(i_blocks.size());
  list.begin.assign(static_cast<size_t>(ni) + 1, 0);
  if (source_blocks.empty() || ni == 0) return list;
  std::vector<Node> nodes;
  nodes.reserve(2 * source_blocks.size());
  build(nodes, source_blocks, 0, static_cast<int>(source_blocks.size()));
  const double cut2 = cutoff * cutoff;
  list.blocks.reserve(static_cast<size_t>(ni) * 16);
  std::vector<int> candidates;
  for (int r0 = 0; r0 < ni; r0 += kRun) {
    const int r1 = std::min(ni, r0 + kRun);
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
    for (int i = r0; i < r1; ++i) {
      const Box& box = i_blocks[static_cast<size_t>(i)];
      for (int b : candidates)
        if (box_distance2(box, source_blocks[static_cast<size_t>(b)]) <= cut2) list.blocks.push_back(b);
      list.begin[static_cast<size_t>(i) + 1] = static_cast<int>(list.blocks.size());
    }
  }
  return list;
}

}  // namespace baresa::varifold_detail
