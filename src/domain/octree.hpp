// An octree over points for the gravity solver: the bounding cube of the particles, split at
// its centre into octants until a node holds at most `leaf_size` particles. Particles are
// sorted so that every node is a contiguous index range; children of a node are contiguous and
// have larger indices than their parent (a reverse sweep over the nodes visits children
// first). No physics here.
//
// Two levels matter besides the leaves: *task nodes*, the first nodes on the way down with at
// most `task_size` particles (each gets its own tasks and writes only its own particles), and
// the *top nodes* above them.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace kestrel {

struct OctreeParameters {
  int leaf_size = 32;
  int task_size = 1000;
};

struct OctreeNode {
  std::int32_t begin = 0, end = 0;  // particle range
  std::int32_t first_child = -1;    // children are contiguous; -1 for a leaf
  std::int8_t child_count = 0;
  std::int8_t depth = 0;
  std::int32_t parent = -1;
  std::int32_t task_node = -1;      // the task node at or above it (-1 for top nodes)
  // The node's descendants are the indices [first_child, descendants_end) (empty for a leaf).
  std::int32_t descendants_end = -1;
  std::array<double, 3> centre{0, 0, 0};  // of the node's cube
  double half_width = 0;
  bool leaf() const { return first_child < 0; }
  std::int32_t count() const { return end - begin; }
};

class Octree {
 public:
  // Sorts the points into the tree: `order[i]` is the old index of the point that goes to
  // position i. The caller permutes its arrays with it. Empty input gives an empty tree.
  static Octree build(std::span<const double> x, std::span<const double> y,
                      std::span<const double> z, const OctreeParameters& params,
                      std::vector<std::size_t>& order);

  std::span<const OctreeNode> nodes() const { return nodes_; }
  // Task nodes in index order (they partition the particles, in particle order).
  std::span<const std::int32_t> task_nodes() const { return task_nodes_; }
  const OctreeParameters& parameters() const { return params_; }
  bool empty() const { return nodes_.empty(); }

 private:
  OctreeParameters params_;
  std::vector<OctreeNode> nodes_;
  std::vector<std::int32_t> task_nodes_;
};

}  // namespace kestrel
