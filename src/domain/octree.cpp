// Building the gravity octree: recursive stable counting sorts into octants.
#include "domain/octree.hpp"

#include <algorithm>
#include <cmath>

namespace kestrel {

namespace {
constexpr int max_depth = 60;  // coincident points end in one (large) leaf

struct Builder {
  std::span<const double> x, y, z;
  const OctreeParameters& params;
  std::vector<OctreeNode>& nodes;
  std::vector<std::int32_t>& task_nodes;
  std::vector<std::size_t>& order;
  std::vector<std::size_t> scratch;

  void split(std::int32_t index, std::int32_t task_node) {
    OctreeNode& node = nodes[index];
    const std::int32_t count = node.count();
    if (task_node < 0 && count <= params.task_size) {
      task_node = index;
      task_nodes.push_back(index);
    }
    node.task_node = task_node;
    if (count <= params.leaf_size || node.depth >= max_depth) {
      if (task_node < 0) {  // a leaf above the task level (task_size < leaf_size)
        node.task_node = index;
        task_nodes.push_back(index);
      }
      node.descendants_end = -1;
      return;
    }
    const auto c = node.centre;
    const double hw = node.half_width;
    const std::int32_t b = node.begin, e = node.end;
    const int depth = node.depth;
    std::array<std::int32_t, 9> start{};
    auto octant = [&](std::size_t i) {
      return (x[i] >= c[0] ? 1 : 0) | (y[i] >= c[1] ? 2 : 0) | (z[i] >= c[2] ? 4 : 0);
    };
    for (std::int32_t i = b; i < e; ++i) ++start[octant(order[i]) + 1];
    for (int o = 0; o < 8; ++o) start[o + 1] += start[o];
    std::array<std::int32_t, 8> next;
    for (int o = 0; o < 8; ++o) next[o] = start[o];
    for (std::int32_t i = b; i < e; ++i) scratch[next[octant(order[i])]++] = order[i];
    std::copy(scratch.begin(), scratch.begin() + count, order.begin() + b);

    const std::int32_t first = static_cast<std::int32_t>(nodes.size());
    int children = 0;
    for (int o = 0; o < 8; ++o) {
      if (start[o + 1] == start[o]) continue;
      OctreeNode child;
      child.begin = b + start[o];
      child.end = b + start[o + 1];
      child.depth = static_cast<std::int8_t>(depth + 1);
      child.parent = index;
      child.half_width = 0.5 * hw;
      child.centre = {c[0] + (o & 1 ? 0.5 : -0.5) * hw, c[1] + (o & 2 ? 0.5 : -0.5) * hw,
                      c[2] + (o & 4 ? 0.5 : -0.5) * hw};
      nodes.push_back(child);
      ++children;
    }
    nodes[index].first_child = first;  // `node` may dangle after push_back
    nodes[index].child_count = static_cast<std::int8_t>(children);
    for (int k = 0; k < children; ++k) split(first + k, task_node);
    nodes[index].descendants_end = static_cast<std::int32_t>(nodes.size());
  }
};
}  // namespace

Octree Octree::build(std::span<const double> x, std::span<const double> y,
                     std::span<const double> z, const OctreeParameters& params,
                     std::vector<std::size_t>& order) {
  Octree t;
  t.params_ = params;
  const std::size_t n = x.size();
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  if (n == 0) return t;
  std::array<double, 3> lo{x[0], y[0], z[0]}, hi = lo;
  for (std::size_t i = 1; i < n; ++i) {
    lo = {std::min(lo[0], x[i]), std::min(lo[1], y[i]), std::min(lo[2], z[i])};
    hi = {std::max(hi[0], x[i]), std::max(hi[1], y[i]), std::max(hi[2], z[i])};
  }
  OctreeNode root;
  root.begin = 0;
  root.end = static_cast<std::int32_t>(n);
  root.centre = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  // A little wider than the points, so that the octant test never sees a point on the edge.
  root.half_width = 0.5 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) * (1 + 1e-9) +
                    1e-300;
  t.nodes_.reserve(2 * n / std::max(params.leaf_size, 1) + 16);
  t.nodes_.push_back(root);
  Builder b{x, y, z, params, t.nodes_, t.task_nodes_, order, std::vector<std::size_t>(n)};
  b.split(0, -1);
  return t;
}

}  // namespace kestrel
