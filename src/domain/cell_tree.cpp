// Building the cell hierarchy and the leaves' neighbour lists.
#include "domain/cell_tree.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace kestrel {

namespace {
constexpr int max_depth = 40;

// The gap between two intervals along one axis (0 when they overlap).
[[gnu::always_inline]] inline double interval_gap(double lo_a, double hi_a, double lo_b,
                                                  double hi_b) {
  return std::max(0.0, std::max(lo_b - hi_a, lo_a - hi_b));
}

// A limit widened by more than the rounding of a distance between boxes, for the tests that
// must keep a superset of the leaf test's pairs (the candidates; a refresh's cells to redo):
// the leaf test from either side of a pair, and the node tests, round differently in the
// last bits. `scale` bounds the coordinates (and shifts) the distances come from.
inline double with_rounding_slack(double limit, double scale) {
  return limit * (1.0 + 1e-12) + 1e-12 * scale;
}

// The leaf test of one leaf (its box b, radius and drift allowance) against k candidates,
// given as arrays in c (8 k doubles: the candidates' shifted boxes' lo x, y, z and hi x, y,
// z, their radii, their drift allowances), with the arithmetic of box_distance: keep[j]
// whether candidate j passes, or-ed into kept[j]; with `marking`, the test widened by
// rounding slack or-ed into near[j]. A function of its own so that the arrays are restrict
// parameters: GCC ignores restrict on local pointers, and without it the byte stores might
// alias the candidates' arrays, which kept the loop scalar (docs/performance.md).
void test_leaf(const BoundingBox& b, double radius_a, double drift_a, std::size_t k,
               const double* __restrict c, std::uint8_t* __restrict keep,
               std::uint8_t* __restrict kept, std::uint8_t* __restrict near,
               std::uint8_t marking, double slack_scale) {
  const double lo_x = b.lo[0], lo_y = b.lo[1], lo_z = b.lo[2];
  const double hi_x = b.hi[0], hi_y = b.hi[1], hi_z = b.hi[2];
  for (std::size_t j = 0; j < k; ++j) {
    const double gx = interval_gap(lo_x, hi_x, c[j], c[3 * k + j]);
    const double gy = interval_gap(lo_y, hi_y, c[k + j], c[4 * k + j]);
    const double gz = interval_gap(lo_z, hi_z, c[2 * k + j], c[5 * k + j]);
    double d2 = 0.0;
    d2 += gx * gx;
    d2 += gy * gy;
    d2 += gz * gz;
    const double distance = std::sqrt(d2);
    const double limit = std::max(radius_a, c[6 * k + j]) + drift_a + c[7 * k + j];
    keep[j] = distance <= limit ? 1 : 0;
    kept[j] |= keep[j];
    const bool close = distance <= with_rounding_slack(limit, slack_scale);
    near[j] = static_cast<std::uint8_t>(near[j] | (marking & (close ? 1 : 0)));
  }
}
}  // namespace

double box_distance(const BoundingBox& a, const BoundingBox& b,
                    const std::array<double, 3>& shift) {
  double d2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double gap = interval_gap(a.lo[d], a.hi[d], b.lo[d] + shift[d], b.hi[d] + shift[d]);
    d2 += gap * gap;
  }
  return std::sqrt(d2);
}

CellTree CellTree::build(const Box& box, std::span<const double> x, std::span<const double> y,
                         std::span<const double> z, std::span<const double> radius,
                         const TreeParameters& params, std::vector<std::size_t>& order,
                         CellTree&& recycled) {
  CellTree t = std::move(recycled);
  t.nodes_.clear();
  t.leaves_.clear();
  t.task_cells_.clear();
  t.task_neighbours_.clear();
  t.lists_current_ = false;
  t.box_ = box;
  t.params_ = params;
  const double max_radius = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, radius.size()), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double m) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) m = std::max(m, radius[i]);
        return m;
      },
      [](double a, double b) { return std::max(a, b); });
  t.grid_ = TopLevelGrid::make(box, max_radius * params.radius_margin, params.max_top_level_cells);

  // Counting sort into the top-level cells, stable (each cell's particles in index order), in
  // chunks of particles: each chunk counts its particles per cell, and then places them
  // after those of the cell's earlier chunks, so the order is that of a serial sort.
  const std::size_t n = x.size();
  const int ncells = t.grid_.cell_count();
  const auto cells = static_cast<std::size_t>(ncells);
  std::vector<std::int32_t>& cell_of = t.cell_of_;
  cell_of.resize(n);
  constexpr std::size_t chunk = 65536;
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::vector<std::int32_t> placed(chunks * cells, 0);  // per chunk and cell
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t b) {
    std::int32_t* count = placed.data() + b * cells;
    for (std::size_t i = b * chunk; i < std::min(n, (b + 1) * chunk); ++i) {
      cell_of[i] = t.grid_.cell_index(x[i], y[i], z[i]);
      ++count[cell_of[i]];
    }
  });
  std::vector<std::int32_t> start(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) {  // a chunk's counts become where it starts placing
    std::int32_t next = start[c];
    for (std::size_t b = 0; b < chunks; ++b) {
      const std::int32_t count = placed[b * cells + c];
      placed[b * cells + c] = next;
      next += count;
    }
    start[c + 1] = next;
  }
  order.resize(n);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t b) {
    std::int32_t* next = placed.data() + b * cells;
    for (std::size_t i = b * chunk; i < std::min(n, (b + 1) * chunk); ++i)
      order[static_cast<std::size_t>(next[cell_of[i]]++)] = i;
  });
  // Each top-level cell is split on its own (its particles' range of `order` is its own),
  // into a part indexed from 0. The parts are then laid out one after the other as a serial
  // split of the cells in grid order lays them out: the top-level cells first, then each
  // cell's other nodes, and the leaves and task cells cell by cell. So the tree is the same
  // for any thread count. (Serial, a sort's new tree in the 128^3 Sedov blast took 43 ms on
  // 2 threads; so, 26 ms. docs/performance.md.)
  std::vector<SubTree>& parts = t.subtrees_;
  parts.resize(static_cast<std::size_t>(ncells));
  const int dimension = box.dimension;
  tbb::parallel_for(0, ncells, [&](int c) {
    SubTree& part = parts[static_cast<std::size_t>(c)];
    part.nodes.clear();
    part.leaves.clear();
    part.task_cells.clear();
    TreeNode root;
    root.begin = start[c];
    root.end = start[c + 1];
    root.top_level_cell = c;
    part.nodes.push_back(root);
    split(part, params, dimension, 0, x, y, z, order, false);
  });
  // Where each part's nodes (but its root), leaves and task cells start.
  std::vector<std::int32_t> node_base(ncells), leaf_base(ncells), task_base(ncells);
  std::int32_t nodes = ncells, leaves = 0, task_cells = 0;
  for (int c = 0; c < ncells; ++c) {
    const SubTree& part = parts[static_cast<std::size_t>(c)];
    node_base[c] = nodes - 1;  // the part's node k > 0 goes to node_base + k
    leaf_base[c] = leaves;
    task_base[c] = task_cells;
    nodes += static_cast<std::int32_t>(part.nodes.size()) - 1;
    leaves += static_cast<std::int32_t>(part.leaves.size());
    task_cells += static_cast<std::int32_t>(part.task_cells.size());
  }
  t.nodes_.resize(static_cast<std::size_t>(nodes));
  t.leaves_.resize(static_cast<std::size_t>(leaves));
  t.task_cells_.resize(static_cast<std::size_t>(task_cells));
  tbb::parallel_for(0, ncells, [&](int c) {
    const SubTree& part = parts[static_cast<std::size_t>(c)];
    const std::int32_t leaf0 = leaf_base[c], task0 = task_base[c];
    auto node_index = [&](std::int32_t k) { return k == 0 ? c : node_base[c] + k; };
    for (std::size_t k = 0; k < part.nodes.size(); ++k) {
      TreeNode node = part.nodes[k];
      if (node.first_child >= 0) node.first_child = node_index(node.first_child);
      if (node.leaf >= 0) node.leaf += leaf0;
      node.leaf_begin += leaf0;
      node.leaf_end += leaf0;
      t.nodes_[static_cast<std::size_t>(node_index(static_cast<std::int32_t>(k)))] = node;
    }
    for (std::size_t k = 0; k < part.leaves.size(); ++k) {
      Leaf leaf = part.leaves[k];
      leaf.node = node_index(leaf.node);
      leaf.task_cell += task0;
      t.leaves_[static_cast<std::size_t>(leaf0) + k] = leaf;
    }
    for (std::size_t k = 0; k < part.task_cells.size(); ++k) {
      TaskCell cell = part.task_cells[k];
      cell.node = node_index(cell.node);
      cell.leaf_begin += leaf0;
      cell.leaf_end += leaf0;
      t.task_cells_[static_cast<std::size_t>(task0) + k] = cell;
    }
  });
  return t;
}

void CellTree::split(SubTree& part, const TreeParameters& params, int dim,
                     std::int32_t node_index, std::span<const double> x,
                     std::span<const double> y, std::span<const double> z,
                     std::vector<std::size_t>& order, bool in_task_cell) {
  std::vector<TreeNode>& nodes = part.nodes;
  std::vector<Leaf>& leaves = part.leaves;
  std::vector<TaskCell>& task_cells = part.task_cells;
  const TreeNode node = nodes[node_index];
  const std::int32_t count = node.end - node.begin;
  nodes[node_index].leaf_begin = nodes[node_index].leaf_end =
      static_cast<std::int32_t>(leaves.size());
  if (count == 0) return;

  // Children split the bounding cube of the node's particles along the evolved axes.
  const int nchildren = 1 << dim;
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::max());
  hi.fill(std::numeric_limits<double>::lowest());
  for (std::int32_t k = node.begin; k < node.end; ++k) {
    const std::size_t i = order[static_cast<std::size_t>(k)];
    const std::array<double, 3> p{x[i], y[i], z[i]};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  std::array<double, 3> mid{};
  for (int d = 0; d < 3; ++d) mid[d] = 0.5 * (lo[d] + hi[d]);
  auto child_of = [&](std::size_t i) {
    const std::array<double, 3> p{x[i], y[i], z[i]};
    int c = 0;
    for (int d = 0; d < dim; ++d) c |= (p[d] >= mid[d] ? 1 : 0) << d;
    return c;
  };
  std::array<std::int32_t, 9> child_start{};
  bool splittable = count > params.leaf_size && node.depth < max_depth;
  if (splittable) {
    for (std::int32_t k = node.begin; k < node.end; ++k)
      ++child_start[child_of(order[static_cast<std::size_t>(k)]) + 1];
    // Coincident particles all fall in one octant: such a node stays a leaf.
    splittable = std::none_of(child_start.begin() + 1, child_start.begin() + nchildren + 1,
                              [&](std::int32_t c) { return c == count; });
  }

  // A node that cannot split (coincident particles) opens a task cell of its own even above
  // task_cell_size: every leaf lies in exactly one task cell.
  const bool opens_task_cell =
      !in_task_cell && (count <= params.task_cell_size || !splittable);
  const std::size_t task_cell_index = task_cells.size();
  if (opens_task_cell) {
    TaskCell tc;
    tc.begin = node.begin;
    tc.end = node.end;
    tc.node = node_index;
    tc.top_level_cell = node.top_level_cell;
    tc.leaf_begin = static_cast<std::int32_t>(leaves.size());
    task_cells.push_back(tc);
  }

  if (!splittable) {
    Leaf leaf;
    leaf.begin = node.begin;
    leaf.end = node.end;
    leaf.node = node_index;
    leaf.task_cell = static_cast<std::int32_t>(task_cells.size()) - 1;
    nodes[node_index].leaf = static_cast<std::int32_t>(leaves.size());
    leaves.push_back(leaf);
  } else {
    for (int c = 0; c < nchildren; ++c) child_start[c + 1] += child_start[c];
    std::vector<std::size_t> segment(order.begin() + node.begin, order.begin() + node.end);
    std::array<std::int32_t, 8> next{};
    for (int c = 0; c < nchildren; ++c) next[c] = child_start[c];
    for (std::size_t i : segment)
      order[static_cast<std::size_t>(node.begin + next[child_of(i)]++)] = i;
    const std::int32_t first = static_cast<std::int32_t>(nodes.size());
    nodes[node_index].first_child = first;
    nodes[node_index].child_count = static_cast<std::int8_t>(nchildren);
    for (int c = 0; c < nchildren; ++c) {
      TreeNode child;
      child.begin = node.begin + child_start[c];
      child.end = node.begin + child_start[c + 1];
      child.depth = static_cast<std::int8_t>(node.depth + 1);
      child.top_level_cell = node.top_level_cell;
      nodes.push_back(child);
    }
    for (int c = 0; c < nchildren; ++c)
      split(part, params, dim, first + c, x, y, z, order, in_task_cell || opens_task_cell);
  }
  nodes[node_index].leaf_end = static_cast<std::int32_t>(leaves.size());
  if (opens_task_cell) task_cells[task_cell_index].leaf_end = nodes[node_index].leaf_end;
}

void CellTree::finish(std::span<const double> x, std::span<const double> y,
                      std::span<const double> z, std::span<const double> radius) {
  update(x, y, z, radius, {});
}

void CellTree::refresh(std::span<const double> x, std::span<const double> y,
                       std::span<const double> z, std::span<const double> radius,
                       std::span<const std::uint8_t> changed) {
  update(x, y, z, radius, lists_current_ ? changed : std::span<const std::uint8_t>{});
}

void CellTree::update(std::span<const double> x, std::span<const double> y,
                      std::span<const double> z, std::span<const double> radius,
                      std::span<const std::uint8_t> changed) {
  const bool full = changed.empty();
  if (full) leaf_of_particle_.assign(x.size(), 0);
  // Each leaf writes only itself, its node and its particles' entries.
  tbb::parallel_for(std::size_t{0}, leaves_.size(), [&](std::size_t l) {
    if (!full && !changed[l]) return;
    Leaf& leaf = leaves_[l];
    TreeNode& node = nodes_[leaf.node];
    BoundingBox b;
    b.lo.fill(std::numeric_limits<double>::max());
    b.hi.fill(std::numeric_limits<double>::lowest());
    double r = 0.0;
    for (std::int32_t i = leaf.begin; i < leaf.end; ++i) {
      if (full) leaf_of_particle_[i] = static_cast<std::int32_t>(l);
      const std::array<double, 3> p{x[i], y[i], z[i]};
      for (int d = 0; d < 3; ++d) {
        b.lo[d] = std::min(b.lo[d], p[d]);
        b.hi[d] = std::max(b.hi[d], p[d]);
      }
      r = std::max(r, radius[i]);
    }
    leaf.radius = planned_radius(r);
    leaf.drift_allowed = params_.drift_fraction * leaf.radius;
    node.box = b;
    node.max_radius = leaf.radius;
    node.max_drift = leaf.drift_allowed;
  });
  // Children come after their parents in nodes_, so a reverse sweep sees children first.
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    TreeNode& node = nodes_[k];
    if (node.first_child < 0 || node.begin == node.end) continue;
    bool first = true;
    for (int c = 0; c < node.child_count; ++c) {
      const TreeNode& child = nodes_[node.first_child + c];
      if (child.begin == child.end) continue;
      if (first) {
        node.box = child.box;
        node.max_radius = child.max_radius;
        node.max_drift = child.max_drift;
        first = false;
      } else {
        for (int d = 0; d < 3; ++d) {
          node.box.lo[d] = std::min(node.box.lo[d], child.box.lo[d]);
          node.box.hi[d] = std::max(node.box.hi[d], child.box.hi[d]);
        }
        node.max_radius = std::max(node.max_radius, child.max_radius);
        node.max_drift = std::max(node.max_drift, child.max_drift);
      }
    }
  }

  double global_radius = 0.0, global_drift = 0.0;
  for (const Leaf& l : leaves_) {
    global_radius = std::max(global_radius, l.radius);
    global_drift = std::max(global_drift, l.drift_allowed);
  }
  const auto& n = grid_.cells_per_dim();
  const auto& w = grid_.cell_size();
  const int dim = box_.dimension;
  // finish() or refresh() may run again on the same tree after the particles drifted (without
  // sorting them again): they may then lie outside their top-level cell, by at most
  // `overhang`, which widens the range of top-level cells searched below. (Right after
  // build() it is zero; an open box's outer faces do not count, that range is clamped.)
  double overhang = 0.0;
  for (int c = 0; c < grid_.cell_count(); ++c) {
    const TreeNode& root = nodes_[c];
    if (root.begin == root.end) continue;
    const std::array<int, 3> idx = grid_.cell_coordinates(c);
    for (int d = 0; d < dim; ++d) {
      const double lo = idx[d] * w[d], hi = lo + w[d];
      if (box_.periodic || idx[d] > 0) overhang = std::max(overhang, lo - root.box.lo[d]);
      if (box_.periodic || idx[d] < n[d] - 1) overhang = std::max(overhang, root.box.hi[d] - hi);
    }
  }
  // Leaf b (shifted) is in leaf a's list when their boxes are within max(r_a, r_b) + drift_a +
  // drift_b. Each task cell first collects, from the top-level cells in its reach, the leaves
  // that pass that test against the whole cell (its box, largest radius and drift, widened by
  // the rounding slack: a superset, since a node failing it has no leaf passing it), sorts
  // them once into the lists' fixed order (by shift, then leaf, so that every sum over
  // neighbours is reproducible), and keeps
  // for each of its leaves those that pass against the leaf. One descent and one sort per task
  // cell instead of per leaf: 1.7x faster than that (docs/performance.md, "Individual time
  // steps"). The task cells it reads come from the same lists. Each task cell on its own (in
  // parallel, into lists kept from the last tree, where they stay: a leaf's range points into
  // its task cell's list, so nothing is copied (a copy into one array cost 2.5 ms of a 64^3
  // rebuild).
  // The coordinates' (and shifts') bound for the supersets' rounding slack.
  double scale = std::max({box_.size[0], box_.size[1], box_.size[2]});
  for (int c = 0; c < grid_.cell_count(); ++c) {
    const TreeNode& root = nodes_[c];
    if (root.begin == root.end) continue;
    for (int d = 0; d < 3; ++d)
      scale = std::max({scale, std::abs(root.box.lo[d]), std::abs(root.box.hi[d])});
  }
  slack_scale_ = scale;
  if (lists_.size() < task_cells_.size()) lists_.resize(task_cells_.size());
  // A refresh (changed leaves given) redoes the lists of the task cells that hold a changed
  // leaf, and then of those whose lists may now differ: a cell whose list holds a changed
  // leaf, or that holds a leaf within the (rounding-widened) test of a changed one. The test
  // is symmetric but for rounding, so no other list can have changed; the other cells keep
  // theirs, which are what a full pass would give.
  // Marking the cells near a changed leaf is only worth its cost when some cell holds none
  // (when every particle moves, as with one global step, every list is redone anyway).
  std::vector<std::uint8_t>& redo = redo_scratch_;
  std::vector<std::uint8_t>& holds_changed = holds_changed_scratch_;
  bool marking = false;
  if (!full) {
    redo.assign(task_cells_.size(), 0);
    holds_changed.assign(task_cells_.size(), 0);
    for (std::size_t c = 0; c < task_cells_.size(); ++c) {
      for (std::int32_t l = task_cells_[c].leaf_begin; l < task_cells_[c].leaf_end; ++l)
        holds_changed[c] |= changed[static_cast<std::size_t>(l)];
      marking = marking || !holds_changed[c];
    }
  }
  auto redo_cell = [&](std::size_t c) {
    const TaskCell& tc = task_cells_[c];
    CellLists& lists = lists_[c];
    lists.found.clear();
    lists.cells_read.clear();
    lists.leaves_read.clear();
    if (tc.leaf_begin == tc.leaf_end) return;
    const TreeNode& cell = nodes_[tc.node];
    std::vector<LeafNeighbour> candidates;
    const double reach = with_rounding_slack(
        std::max(cell.max_radius, global_radius) + cell.max_drift + global_drift + overhang,
        scale);
    std::array<int, 3> first{0, 0, 0}, last{0, 0, 0};
    for (int d = 0; d < dim; ++d) {
      first[d] = static_cast<int>(std::floor((cell.box.lo[d] - reach) / w[d]));
      last[d] = static_cast<int>(std::floor((cell.box.hi[d] + reach) / w[d]));
      if (!box_.periodic) {
        first[d] = std::max(first[d], 0);
        last[d] = std::min(last[d], n[d] - 1);
      }
    }
    for (int i = first[0]; i <= last[0]; ++i)
      for (int j = first[1]; j <= last[1]; ++j)
        for (int k = first[2]; k <= last[2]; ++k) {
          const std::array<int, 3> idx{i, j, k};
          std::array<int, 3> wrapped{};
          std::array<double, 3> shift{0, 0, 0};
          for (int d = 0; d < 3; ++d) {
            const int m = ((idx[d] % n[d]) + n[d]) % n[d];
            wrapped[d] = m;
            shift[d] = static_cast<double>((idx[d] - m) / n[d]) * box_.size[d];
          }
          const int root = (wrapped[0] * n[1] + wrapped[1]) * n[2] + wrapped[2];
          collect_neighbours(cell, root, shift, candidates);
        }
    std::sort(candidates.begin(), candidates.end(),
              [](const LeafNeighbour& p, const LeafNeighbour& q) {
                if (p.shift != q.shift) return p.shift < q.shift;
                return p.leaf < q.leaf;
              });
    // The test of each leaf against every candidate runs over the candidates' shifted boxes,
    // radii and drift allowances copied into arrays, a loop the compiler vectorises (with the
    // same arithmetic as box_distance, so the same lists); the candidates that pass are then
    // copied in order.
    const std::size_t k = candidates.size();
    thread_local std::vector<double> arrays;
    thread_local std::vector<std::uint8_t> keep_flags;
    arrays.resize(8 * k);
    keep_flags.resize(k);
    double* const a = arrays.data();
    for (std::size_t j = 0; j < k; ++j) {
      const Leaf& other = leaves_[candidates[j].leaf];
      const BoundingBox& ob = nodes_[other.node].box;
      for (int d = 0; d < 3; ++d) {
        a[d * k + j] = ob.lo[d] + candidates[j].shift[d];
        a[(3 + d) * k + j] = ob.hi[d] + candidates[j].shift[d];
      }
      a[6 * k + j] = other.radius;
      a[7 * k + j] = other.drift_allowed;
    }
    std::uint8_t* const keep = keep_flags.data();
    thread_local std::vector<std::uint8_t> kept_flags, near_flags;
    kept_flags.assign(k, 0);
    near_flags.assign(k, 0);
    std::uint8_t* const kept = kept_flags.data();  // by any of the cell's leaves
    // In a refresh, within the widened test of a changed leaf of the cell: the candidates
    // whose cells' lists are redone too.
    std::uint8_t* const near = near_flags.data();
    for (std::int32_t l = tc.leaf_begin; l < tc.leaf_end; ++l) {
      const Leaf& leaf = leaves_[l];
      test_leaf(nodes_[leaf.node].box, leaf.radius, leaf.drift_allowed, k, a, keep, kept, near,
                marking && changed[static_cast<std::size_t>(l)] ? 1 : 0, scale);
      // Every candidate written, the next one over it unless kept: no branch to mispredict.
      Leaf& target = leaves_[l];
      std::size_t end = lists.found.size();
      target.neighbours_begin = static_cast<std::int32_t>(end);
      lists.found.resize(end + k);
      LeafNeighbour* const out = lists.found.data();
      for (std::size_t j = 0; j < k; ++j) {
        out[end] = candidates[j];
        end += keep[j];
      }
      lists.found.resize(end);
      target.neighbours_end = static_cast<std::int32_t>(end);
    }
    for (std::size_t j = 0; j < k; ++j)
      if (kept[j]) {
        lists.cells_read.push_back(leaves_[candidates[j].leaf].task_cell);
        lists.leaves_read.push_back(candidates[j].leaf);
      }
    if (marking)
      for (std::size_t j = 0; j < k; ++j)
        if (near[j])
          std::atomic_ref<std::uint8_t>(
              redo[static_cast<std::size_t>(leaves_[candidates[j].leaf].task_cell)])
              .store(1, std::memory_order_relaxed);
    std::sort(lists.cells_read.begin(), lists.cells_read.end());
    lists.cells_read.erase(std::unique(lists.cells_read.begin(), lists.cells_read.end()),
                           lists.cells_read.end());
  };
  std::atomic<std::size_t> redone{0};
  if (full) {
    tbb::parallel_for(std::size_t{0}, task_cells_.size(), [&](std::size_t c) { redo_cell(c); });
    redone = task_cells_.size();
  } else {
    tbb::parallel_for(std::size_t{0}, task_cells_.size(), [&](std::size_t c) {
      if (!holds_changed[c]) return;
      redo_cell(c);
      redone.fetch_add(1, std::memory_order_relaxed);
    });
    tbb::parallel_for(std::size_t{0}, task_cells_.size(), [&](std::size_t c) {
      if (holds_changed[c]) return;
      const auto& read = lists_[c].leaves_read;
      const bool due =
          std::atomic_ref<std::uint8_t>(redo[c]).load(std::memory_order_relaxed) != 0 ||
          std::any_of(read.begin(), read.end(),
                      [&](std::int32_t l) { return changed[static_cast<std::size_t>(l)] != 0; });
      if (!due) return;
      redo_cell(c);
      redone.fetch_add(1, std::memory_order_relaxed);
    });
  }
  lists_redone_ = redone.load();
  lists_current_ = true;
  neighbour_entries_ = 0;
  task_neighbours_.clear();
  for (std::size_t c = 0; c < task_cells_.size(); ++c) {
    TaskCell& tc = task_cells_[c];
    neighbour_entries_ += lists_[c].found.size();
    tc.neighbours_begin = static_cast<std::int32_t>(task_neighbours_.size());
    task_neighbours_.insert(task_neighbours_.end(), lists_[c].cells_read.begin(),
                            lists_[c].cells_read.end());
    tc.neighbours_end = static_cast<std::int32_t>(task_neighbours_.size());
  }
}

void CellTree::collect_neighbours(const TreeNode& target, std::int32_t node_index,
                                  const std::array<double, 3>& shift,
                                  std::vector<LeafNeighbour>& out) const {
  const TreeNode& node = nodes_[node_index];
  if (node.begin == node.end) return;
  const double d = box_distance(target.box, node.box, shift);
  if (d > with_rounding_slack(std::max(target.max_radius, node.max_radius) + target.max_drift +
                                  node.max_drift,
                              slack_scale_))
    return;
  if (node.first_child < 0) {
    out.push_back({node.leaf, shift});
    return;
  }
  for (int c = 0; c < node.child_count; ++c)
    collect_neighbours(target, node.first_child + c, shift, out);
}

}  // namespace kestrel
