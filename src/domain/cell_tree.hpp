// The cell hierarchy: a top-level grid of cells, each split recursively in octants (quadrants
// in 2D, halves in 1D), with particles sorted so that every cell is a contiguous index range.
//
// Three levels matter:
//  - top-level cells (the grid, unit of domain decomposition for MPI later),
//  - task cells: the first cells on the way down holding at most `task_cell_size` particles;
//    each gets its own tasks and writes only its own particles,
//  - leaves: cells of at most `leaf_size` particles; the neighbour loops run leaf against leaf,
//    and each leaf keeps the list of leaves (with periodic shifts) its particles may interact
//    with, built at rebuild time with margins for drift and growth of the interaction radius.
// No physics here: the caller gives each particle an interaction radius.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "domain/box.hpp"
#include "domain/top_level_grid.hpp"

namespace kestrel {

struct TreeParameters {
  int task_cell_size = 400;     // Scheduler:cell_split_size
  int leaf_size = 32;           // particles per leaf of the neighbour loops
  int max_top_level_cells = 12; // Scheduler:max_top_level_cells (per axis)
  double radius_margin = 1.1;   // radii may grow by this factor before a rebuild
  double drift_fraction = 0.1; // particles may drift this fraction of their leaf's radius
};

struct BoundingBox {
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
};

struct TreeNode {
  std::int32_t begin = 0, end = 0;  // particle range
  std::int32_t first_child = -1;    // children are contiguous; -1 for a leaf
  std::int32_t leaf = -1;           // index into the leaves for a leaf node
  std::int8_t child_count = 0;
  std::int8_t depth = 0;
  std::int32_t top_level_cell = 0;
  std::int32_t leaf_begin = 0, leaf_end = 0;  // the leaves below (or this one)
  BoundingBox box;                  // of the particles at rebuild time
  double max_radius = 0;            // largest planned interaction radius below
  double max_drift = 0;             // largest drift allowance below
};

// A leaf's possible interaction partner: another leaf and the periodic shift to add to its
// positions (zero for an open box or the same image).
struct LeafNeighbour {
  std::int32_t leaf;
  std::array<double, 3> shift;
};


struct Leaf {
  std::int32_t begin = 0, end = 0;  // particle range
  std::int32_t node = 0;            // its TreeNode
  std::int32_t task_cell = 0;
  double radius = 0;          // planned interaction radius: radius_margin x largest at rebuild
  double drift_allowed = 0;   // a particle drifting further forces a rebuild
  std::int32_t neighbours_begin = 0, neighbours_end = 0;  // into its task cell's list
};

struct TaskCell {
  std::int32_t begin = 0, end = 0;            // particle range
  std::int32_t leaf_begin = 0, leaf_end = 0;  // leaves it holds
  std::int32_t node = 0;
  std::int32_t top_level_cell = 0;
  int owner_rank = 0;  // the MPI rank that owns it (all 0 until the MPI layer)
  std::int32_t neighbours_begin = 0, neighbours_end = 0;  // task cells it reads, incl. itself
};

class CellTree {
 public:
  // Sorts particles into the hierarchy. `order[i]` is the old index of the particle that goes
  // to position i: the caller permutes every particle array with it, then calls finish().
  // `recycled`, a tree no longer needed, lends its storage (its arrays keep their capacity):
  // at 2 M particles allocating and clearing ~100 MB of fresh neighbour lists cost more than
  // building them (docs/performance.md, "Individual time steps").
  static CellTree build(const Box& box, std::span<const double> x, std::span<const double> y,
                        std::span<const double> z, std::span<const double> radius,
                        const TreeParameters& params, std::vector<std::size_t>& order,
                        CellTree&& recycled);
  static CellTree build(const Box& box, std::span<const double> x, std::span<const double> y,
                        std::span<const double> z, std::span<const double> radius,
                        const TreeParameters& params, std::vector<std::size_t>& order) {
    return build(box, x, y, z, radius, params, order, CellTree{});
  }

  // With the particles in tree order: bounding boxes, radii and neighbour lists. It may run
  // again later on the same tree, after the particles moved or their radii changed (as long
  // as the particle order is kept): the lists are then those of the new positions and radii.
  void finish(std::span<const double> x, std::span<const double> y, std::span<const double> z,
              std::span<const double> radius);
  // finish() again for the leaves flagged in `changed` (one flag per leaf) only: their boxes,
  // radii and drift allowances are taken from the particles, the other leaves keep those of
  // the last finish() or refresh(), and the neighbour lists are redone only for the task
  // cells whose lists may differ. The lists are then exactly those a finish() would make
  // from the leaves' boxes, radii and allowances as they now stand (a full finish() if the
  // tree has none yet). A caller that leaves a leaf unchanged after its particles moved or
  // their radii changed must account for that itself (the SPH solver keeps counting their
  // drift against the allowance).
  void refresh(std::span<const double> x, std::span<const double> y, std::span<const double> z,
               std::span<const double> radius, std::span<const std::uint8_t> changed);
  // The task cells whose lists the last finish() or refresh() made.
  std::size_t lists_redone() const { return lists_redone_; }
  // A leaf's planned interaction radius (Leaf::radius) for the largest radius among its
  // particles.
  double planned_radius(double largest) const { return params_.radius_margin * largest; }

  const Box& box() const { return box_; }
  const TopLevelGrid& grid() const { return grid_; }
  const TreeParameters& parameters() const { return params_; }
  std::span<const TreeNode> nodes() const { return nodes_; }
  std::span<const Leaf> leaves() const { return leaves_; }
  std::span<const TaskCell> task_cells() const { return task_cells_; }
  // The leaves (with periodic shifts) a leaf's particles may interact with, in a fixed order.
  std::span<const LeafNeighbour> leaf_neighbours(const Leaf& l) const {
    return std::span(lists_[l.task_cell].found)
        .subspan(l.neighbours_begin, l.neighbours_end - l.neighbours_begin);
  }
  std::span<const std::int32_t> task_cell_neighbours(const TaskCell& t) const {
    return std::span(task_neighbours_)
        .subspan(t.neighbours_begin, t.neighbours_end - t.neighbours_begin);
  }
  // The length of all leaves' neighbour lists together.
  std::size_t neighbour_entries() const { return neighbour_entries_; }
  // The leaf holding particle i.
  std::int32_t leaf_of(std::size_t i) const { return leaf_of_particle_[i]; }

 private:
  void update(std::span<const double> x, std::span<const double> y, std::span<const double> z,
              std::span<const double> radius, std::span<const std::uint8_t> changed);
  // One top-level cell's part of the hierarchy, built on its own (in parallel with the
  // others): its nodes (its root first), leaves and task cells, indexed within the part.
  struct SubTree {
    std::vector<TreeNode> nodes;
    std::vector<Leaf> leaves;
    std::vector<TaskCell> task_cells;
  };
  // Splits node `node` of `part` recursively, appending the nodes, leaves and task cells
  // below it to the part.
  static void split(SubTree& part, const TreeParameters& params, int dim,
                    std::int32_t node, std::span<const double> x, std::span<const double> y,
                    std::span<const double> z, std::vector<std::size_t>& order,
                    bool in_task_cell);
  // The leaves below `node` (shifted) within max(radius) + drifts of `target`'s box.
  void collect_neighbours(const TreeNode& target, std::int32_t node,
                          const std::array<double, 3>& shift,
                          std::vector<LeafNeighbour>& out) const;

  Box box_;
  TopLevelGrid grid_;
  TreeParameters params_;
  std::vector<TreeNode> nodes_;  // top-level cells first, in grid order
  std::vector<Leaf> leaves_;
  std::vector<TaskCell> task_cells_;
  std::vector<std::int32_t> task_neighbours_;
  std::vector<std::int32_t> leaf_of_particle_;
  // finish()'s lists, per task cell (the leaves' ranges point into them), kept for the next tree.
  struct CellLists {
    std::vector<LeafNeighbour> found;  // its leaves' lists, one after the other
    std::vector<std::int32_t> cells_read;
    // The leaves in `found` (each once per shift it appears with), for refresh()'s search of
    // the lists holding a changed leaf: 4 bytes an entry to read instead of found's 32.
    std::vector<std::int32_t> leaves_read;
  };
  std::vector<CellLists> lists_;
  std::size_t neighbour_entries_ = 0;
  bool lists_current_ = false;  // finish() has made lists for this tree's leaves
  std::size_t lists_redone_ = 0;
  std::vector<std::uint8_t> redo_scratch_;  // refresh(): the task cells to redo
  std::vector<std::uint8_t> holds_changed_scratch_;  // refresh(): cells holding a changed leaf
  double slack_scale_ = 1.0;  // bound on coordinates and shifts, for rounding slack
  std::vector<std::int32_t> cell_of_;  // build()'s top-level cell of each particle
  std::vector<SubTree> subtrees_;      // build()'s parts, one per top-level cell
};

// Squared distance from a point to a box (0 inside). Always inlined: it is the neighbour
// loops' leaf test, and left to GCC's heuristics it was called out of line from some of them
// (docs/performance.md).
[[gnu::always_inline]] inline double point_box_distance_squared(double x, double y, double z,
                                                                const BoundingBox& b) {
  const double dx = std::max({0.0, b.lo[0] - x, x - b.hi[0]});
  const double dy = std::max({0.0, b.lo[1] - y, y - b.hi[1]});
  const double dz = std::max({0.0, b.lo[2] - z, z - b.hi[2]});
  return dx * dx + dy * dy + dz * dz;
}

// Distance between two boxes, the second shifted by `shift` (0 when they overlap).
double box_distance(const BoundingBox& a, const BoundingBox& b,
                    const std::array<double, 3>& shift);

}  // namespace kestrel
