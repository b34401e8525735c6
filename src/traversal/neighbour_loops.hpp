// The only neighbour loops in Kestrel: a gather over a leaf's neighbour leaves, and the O(N^2)
// brute-force reference the tests compare it with. Both are templated on the interaction:
//   Sum                       the accumulator type, value-initialised per particle;
//   pair(i, j, separation)    what j adds to i (a value accumulate(sum, value) understands);
//   finish(i, sum)            stores the result.
// Every sum runs over neighbours in a fixed order (by periodic shift, then particle index), so results do not depend on the number of threads.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "domain/box.hpp"
#include "domain/cell_tree.hpp"
#include "physics/hydro/sph_equations.hpp"

namespace kestrel {

struct PositionView {
  const double* x;
  const double* y;
  const double* z;
};

// How far particle i reaches: j is a neighbour when r_ij^2 < max(reach_i^2, reach_j^2), the
// second term only for symmetric interactions (the force), where `squared_of` is given.
struct Reach {
  double squared_i;
  const double* squared_of = nullptr;  // per particle, or null for a one-sided interaction
};

// The current extent of every leaf (its particles' bounding box, and for symmetric
// interactions the largest squared reach inside it), so whole leaves out of reach are skipped.
struct LeafExtents {
  const BoundingBox* box;
  const double* max_reach_squared = nullptr;  // per leaf, for symmetric interactions
  const std::uint8_t* visit = nullptr;  // per leaf, if given: only leaves marked non-zero
};

// Sums pair(i, j, separation) over neighbours j handed to it one by one, in a fixed order:
// neighbour k goes to partial sum k % lanes of each field, and the partial sums are combined
// in lane order at the end (so results are reproducible and independent of the threads),
// which lets the compiler evaluate `lanes` pairs at once in vector registers. The neighbours
// wait in a small buffer; add() writes unconditionally and keeps an entry only if `keep`, so
// the filtering loops have no unpredictable branch. Sum is a plain struct of doubles;
// Sum::maximum_fields marks the fields that are maxima.
template <class Sum>
class LaneSums {
 public:
  static constexpr int lanes = 8;
  static constexpr int capacity = 128;

  template <class Pair>
  void add(std::size_t i, std::uint32_t j, double dx, double dy, double dz, double r2, bool keep,
           Pair& pair) {
    index_[n_] = j;
    dx_[n_] = dx;
    dy_[n_] = dy;
    dz_[n_] = dz;
    r2_[n_] = r2;
    n_ += keep ? 1 : 0;
    if (n_ == capacity) flush(i, pair);
  }

  template <class Pair>
  Sum total(std::size_t i, Pair& pair) {
    flush(i, pair);
    std::array<double, fields> total{};
    for (int f = 0; f < fields; ++f)
      for (int l = 0; l < lanes; ++l)
        total[f] = Sum::maximum_fields[f] ? std::max(total[f], partial_[f][l])
                                          : total[f] + partial_[f][l];
    return std::bit_cast<Sum>(total);
  }

 private:
  static constexpr int fields = static_cast<int>(sizeof(Sum) / sizeof(double));
  static_assert(sizeof(Sum) == fields * sizeof(double) && Sum::maximum_fields.size() == fields);

  template <class Pair>
  void flush(std::size_t i, Pair& pair) {
    // Pad to whole vectors with i itself far away: such a pair adds exactly zero.
    const int padded = (n_ + lanes - 1) / lanes * lanes;
    for (int k = n_; k < padded; ++k) {
      index_[k] = static_cast<std::uint32_t>(i);
      dx_[k] = dy_[k] = dz_[k] = 0.0;
      r2_[k] = std::numeric_limits<double>::max();
    }
    for (int k0 = 0; k0 < padded; k0 += lanes)
      for (int l = 0; l < lanes; ++l) {
        const int k = k0 + l;
        const auto d = std::bit_cast<std::array<double, fields>>(
            pair(i, std::size_t{index_[k]}, PairSeparation{dx_[k], dy_[k], dz_[k], r2_[k]}));
#pragma GCC unroll 16
        for (int f = 0; f < fields; ++f)
          partial_[f][l] = Sum::maximum_fields[f] ? std::max(partial_[f][l], d[f])
                                                  : partial_[f][l] + d[f];
      }
    n_ = 0;
  }

  alignas(64) std::uint32_t index_[capacity + lanes];
  alignas(64) double dx_[capacity + lanes], dy_[capacity + lanes], dz_[capacity + lanes],
      r2_[capacity + lanes];
  alignas(64) double partial_[fields][lanes] = {};
  int n_ = 0;
};

// Sum over the neighbours of one particle i (in `leaf`) of pair(i, j, separation). Candidates
// from the leaf's neighbour list are first filtered by distance into LaneSums' buffer, so the
// (vectorised) pair function runs on neighbours only; the buffer is flushed in candidate order,
// so the sum is the same as a plain sequential one.
template <class Sum, class Pair>
inline Sum gather_particle(const CellTree& tree, const Leaf& leaf, std::size_t i,
                           PositionView pos, const Reach& reach, const LeafExtents& extents,
                           Pair&& pair) {
  LaneSums<Sum> sums;
  const double xi = pos.x[i], yi = pos.y[i], zi = pos.z[i];
  const auto leaves = tree.leaves();
  for (const LeafNeighbour& nb : tree.leaf_neighbours(leaf)) {
    // Positions of i relative to the shifted image of the neighbour leaf.
    if (extents.visit && !extents.visit[nb.leaf]) continue;
    const double sx = xi - nb.shift[0], sy = yi - nb.shift[1], sz = zi - nb.shift[2];
    const double leaf_limit =
        extents.max_reach_squared
            ? std::max(reach.squared_i, extents.max_reach_squared[nb.leaf])
            : reach.squared_i;
    if (point_box_distance_squared(sx, sy, sz, extents.box[nb.leaf]) >= leaf_limit) continue;
    const Leaf& other = leaves[nb.leaf];
    for (std::int32_t jj = other.begin; jj < other.end; ++jj) {
      const std::size_t j = static_cast<std::size_t>(jj);
      const double dx = sx - pos.x[j], dy = sy - pos.y[j], dz = sz - pos.z[j];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double limit =
          reach.squared_of ? std::max(reach.squared_i, reach.squared_of[j]) : reach.squared_i;
      sums.add(i, static_cast<std::uint32_t>(j), dx, dy, dz, r2, r2 < limit, pair);
    }
  }
  return sums.total(i, pair);
}

// The particles within a reach of one particle, with their separations, in the order
// gather_particle meets them: filled once by collect_candidates, then summed over for several
// smaller reaches by gather_candidates (the ghost's iterations on h), which gives exactly what
// gather_particle gives for that reach (the same neighbours in the same order).
struct NeighbourCandidates {
  std::vector<std::uint32_t> index;
  std::vector<double> dx, dy, dz, r2;
  std::size_t size = 0;
  double reach_squared = 0;  // collected for one-sided reaches up to this
};

inline void collect_candidates(const CellTree& tree, const Leaf& leaf, std::size_t i,
                               PositionView pos, double reach_squared, const BoundingBox* boxes,
                               NeighbourCandidates& out) {
  out.size = 0;
  out.reach_squared = reach_squared;
  const double xi = pos.x[i], yi = pos.y[i], zi = pos.z[i];
  const auto leaves = tree.leaves();
  for (const LeafNeighbour& nb : tree.leaf_neighbours(leaf)) {
    const double sx = xi - nb.shift[0], sy = yi - nb.shift[1], sz = zi - nb.shift[2];
    if (point_box_distance_squared(sx, sy, sz, boxes[nb.leaf]) >= reach_squared) continue;
    const Leaf& other = leaves[nb.leaf];
    const std::size_t room = out.size + static_cast<std::size_t>(other.end - other.begin);
    if (out.index.size() < room) {
      const std::size_t grown = std::max(room, 2 * out.index.size());
      out.index.resize(grown);
      out.dx.resize(grown);
      out.dy.resize(grown);
      out.dz.resize(grown);
      out.r2.resize(grown);
    }
    std::uint32_t* index = out.index.data();
    double *bdx = out.dx.data(), *bdy = out.dy.data(), *bdz = out.dz.data(),
           *br2 = out.r2.data();
    std::size_t n = out.size;
    for (std::int32_t jj = other.begin; jj < other.end; ++jj) {
      const std::size_t j = static_cast<std::size_t>(jj);
      const double dx = sx - pos.x[j], dy = sy - pos.y[j], dz = sz - pos.z[j];
      const double r2 = dx * dx + dy * dy + dz * dz;
      index[n] = static_cast<std::uint32_t>(j);
      bdx[n] = dx;
      bdy[n] = dy;
      bdz[n] = dz;
      br2[n] = r2;
      n += r2 < reach_squared ? 1 : 0;
    }
    out.size = n;
  }
}

// gather_particle for a one-sided reach (Reach{reach_squared}, reach_squared at most the
// candidates' own) over collected candidates.
template <class Sum, class Pair>
inline Sum gather_candidates(const NeighbourCandidates& candidates, std::size_t i,
                             double reach_squared, Pair&& pair) {
  LaneSums<Sum> sums;
  for (std::size_t k = 0; k < candidates.size; ++k)
    sums.add(i, candidates.index[k], candidates.dx[k], candidates.dy[k], candidates.dz[k],
             candidates.r2[k], candidates.r2[k] < reach_squared, pair);
  return sums.total(i, pair);
}

// The reference: every particle against every particle and, in a periodic box, against their
// images up to `images` boxes away along each periodic axis (enough for every pair when the
// interaction range is at most `images` box sizes).
template <class Sum, class Pair, class Finish>
inline void gather_brute_force(const Box& box, int images, std::size_t n, PositionView pos,
                               Pair&& pair, Finish&& finish) {
  const int range = box.periodic ? images : 0;
  const int rx = range, ry = box.dimension > 1 ? range : 0, rz = box.dimension > 2 ? range : 0;
  for (std::size_t i = 0; i < n; ++i) {
    Sum sum{};
    for (int a = -rx; a <= rx; ++a)
      for (int b = -ry; b <= ry; ++b)
        for (int c = -rz; c <= rz; ++c)
          for (std::size_t j = 0; j < n; ++j) {
            const double dx = pos.x[i] - (pos.x[j] + a * box.size[0]);
            const double dy = pos.y[i] - (pos.y[j] + b * box.size[1]);
            const double dz = pos.z[i] - (pos.z[j] + c * box.size[2]);
            accumulate(sum, pair(i, j, PairSeparation{dx, dy, dz, dx * dx + dy * dy + dz * dz}));
          }
    finish(i, sum);
  }
}

}  // namespace kestrel
