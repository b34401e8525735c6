// The only neighbour loops in Kestrel: a gather over a leaf's neighbour leaves, and the O(N^2)
// brute-force reference the tests compare it with. Both are templated on the interaction:
//   Sum                       the accumulator type, value-initialised per particle;
//   pair(i, j, separation)    what j adds to i (a value accumulate(sum, value) understands);
//   finish(i, sum)            stores the result.
// Every sum runs over neighbours in a fixed order (by periodic shift, then particle index), so
// results do not depend on the number of threads.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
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
  // Per leaf, if given: only leaves whose key is below visit_below.
  const double* visit_key = nullptr;
  double visit_below = 0;
  // Per particle, if given: only particles whose key is below visit_below (tested with the
  // distance, so the pair function never sees the others).
  const double* particle_key = nullptr;
};

// The particles j of [begin, end) within reach of the point (sx, sy, sz) (i's position
// relative to the leaf's periodic image): r2 < max(reach_squared_i, reach_squared_of[j]), or
// r2 < reach_squared_i when reach_squared_of is null; and key[j] < key_below when key is
// given. Appends their indices and separations at n of the five arrays, in index order, and
// returns the new n; it may write up to filter_slack entries past the last one kept. With
// AVX-512 (the -march=native build on this machine) eight candidates at a time, compressed
// into place in registers; otherwise one at a time, written unconditionally and kept by
// advancing n (no unpredictable branch). Both keep the same particles in the same order; r2
// may differ in the last bit, since the compiler may contract the scalar sum of squares into
// FMAs (C++ allows it) and the vector one is written out (the 64^3 Sedov blast: the same
// interaction counts in every step, L1 norms equal to 13 digits). Each build is deterministic
// either way. The filter was a quarter of that run's time (docs/performance.md, "Individual
// time steps").
inline constexpr std::size_t filter_slack = 8;

#if defined(__AVX512F__) && defined(__AVX512VL__)
// The kept lanes of a group of eight candidates (their indices, separations and r2) appended
// at n of the five arrays, compressed in registers and stored whole (a compressing store to
// memory is slow on AMD Zen 4, hence filter_slack); returns the new n.
[[gnu::always_inline]] inline std::size_t append_kept(__mmask8 keep, __m256i j, __m512d ddx,
                                                      __m512d ddy, __m512d ddz, __m512d rr,
                                                      std::uint32_t* index, double* dx,
                                                      double* dy, double* dz, double* r2,
                                                      std::size_t n) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(index + n), _mm256_maskz_compress_epi32(keep, j));
  _mm512_storeu_pd(dx + n, _mm512_maskz_compress_pd(keep, ddx));
  _mm512_storeu_pd(dy + n, _mm512_maskz_compress_pd(keep, ddy));
  _mm512_storeu_pd(dz + n, _mm512_maskz_compress_pd(keep, ddz));
  _mm512_storeu_pd(r2 + n, _mm512_maskz_compress_pd(keep, rr));
  return n + static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
}
#endif

// Always inlined: left to GCC's heuristics it was called out of line from some loops.
[[gnu::always_inline]] inline std::size_t filter_within_reach(
    double sx, double sy, double sz, PositionView pos, std::int32_t begin, std::int32_t end,
    double reach_squared_i, const double* reach_squared_of, std::uint32_t* index, double* dx,
    double* dy, double* dz, double* r2, std::size_t n, const double* key = nullptr,
    double key_below = 0) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const __m512d vx = _mm512_set1_pd(sx), vy = _mm512_set1_pd(sy), vz = _mm512_set1_pd(sz);
  const __m512d reach_i = _mm512_set1_pd(reach_squared_i);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (std::int32_t j0 = begin; j0 < end; j0 += 8) {
    const int count = std::min(8, end - j0);
    const __mmask8 valid = static_cast<__mmask8>(count == 8 ? 0xFF : (1u << count) - 1u);
    const __m512d ddx = _mm512_sub_pd(vx, _mm512_maskz_loadu_pd(valid, pos.x + j0));
    const __m512d ddy = _mm512_sub_pd(vy, _mm512_maskz_loadu_pd(valid, pos.y + j0));
    const __m512d ddz = _mm512_sub_pd(vz, _mm512_maskz_loadu_pd(valid, pos.z + j0));
    // (dx dx + dy dy) + dz dz, without FMA contraction.
    const __m512d rr = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(ddx, ddx), _mm512_mul_pd(ddy, ddy)), _mm512_mul_pd(ddz, ddz));
    // std::max(a, b): b where a < b, else a.
    __m512d limit = reach_i;
    if (reach_squared_of) {
      const __m512d other = _mm512_maskz_loadu_pd(valid, reach_squared_of + j0);
      limit = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(reach_i, other, _CMP_LT_OQ), reach_i, other);
    }
    __mmask8 keep = _mm512_mask_cmp_pd_mask(valid, rr, limit, _CMP_LT_OQ);
    if (key)
      keep = _mm512_mask_cmp_pd_mask(keep, _mm512_maskz_loadu_pd(valid, key + j0),
                                     _mm512_set1_pd(key_below), _CMP_LT_OQ);
    n = append_kept(keep, _mm256_add_epi32(_mm256_set1_epi32(j0), lane), ddx, ddy, ddz, rr,
                    index, dx, dy, dz, r2, n);
  }
#else
  for (std::int32_t jj = begin; jj < end; ++jj) {
    const std::size_t j = static_cast<std::size_t>(jj);
    const double ddx = sx - pos.x[j], ddy = sy - pos.y[j], ddz = sz - pos.z[j];
    const double rr = ddx * ddx + ddy * ddy + ddz * ddz;
    const double limit =
        reach_squared_of ? std::max(reach_squared_i, reach_squared_of[j]) : reach_squared_i;
    index[n] = static_cast<std::uint32_t>(j);
    dx[n] = ddx;
    dy[n] = ddy;
    dz[n] = ddz;
    r2[n] = rr;
    n += rr < limit && (!key || key[j] < key_below) ? 1 : 0;
  }
#endif
  return n;
}

// Sums pair(i, j, separation) over neighbours j handed to it one by one, in a fixed order:
// neighbour k goes to partial sum k % lanes, and the partial sums are combined in lane order
// at the end (so results are reproducible and independent of the threads). The neighbours
// wait in a small buffer; add() writes unconditionally and keeps an entry only if `keep`, so
// the filtering loops have no unpredictable branch. Sum is a plain struct of doubles with an
// accumulate(Sum&, const Sum&) (found by argument-dependent lookup) that adds a pair's
// increment field by field (maxima by std::max).
// The loop over the lanes is what GCC vectorises, one pair per vector element (the results
// equal the scalar code's to round-off, and do not depend on the threads). What that needs
// (docs/performance.md, 2026-12-21): the partial sums stored field-major (partial_[f][l]: a
// struct per lane is a strided group of 7-11 fields, which GCC 12 will not vectorise), a
// local copy of them in flush_vectors (through `this` they might alias the particle arrays
// the pair function gathers from), the lane loop kept rolled, and pair functions whose loads
// are unconditional (GCC 12 cannot vectorise a gather under a mask, nor one of 1-byte values).
// An edit can undo it silently: compile tasks/sph_solver_3d.cpp with -fopt-info-vec-optimized
// and look for "loop vectorized" at the lane loop's line (-fdump-tree-vect-details says why
// not; the truncated Gaussian's lanes stay scalar, its expm1 has no vector version).
// Each pair's increment goes into the partial sums field by field: reading a pair's result
// back from memory as an array of fields (as this class once did) made GCC store the result
// in pieces and load it whole, a store-forwarding stall on every pair that took a third of
// the scalar force loop's time (docs/performance.md).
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
    if (n_ == capacity) flush_vectors(i, pair);
  }

  // add() for the particles of [begin, end) within reach (filter_within_reach), a vector's
  // worth at a time. The count is kept in a local between flushes (here and in
  // add_candidates): as the member n_, every store of an index (an unsigned int, which may
  // alias an int) forced it back to memory and in again, on the loop's critical path.
  template <class Pair>
  void add_within_reach(std::size_t i, double sx, double sy, double sz, PositionView pos,
                        std::int32_t begin, std::int32_t end, double reach_squared_i,
                        const double* reach_squared_of, const double* key, double key_below,
                        Pair& pair) {
    std::size_t n = static_cast<std::size_t>(n_);
    for (std::int32_t j0 = begin; j0 < end; j0 += lanes) {
      if (n > capacity - lanes) {
        n_ = static_cast<int>(n);
        flush_vectors(i, pair);
        n = static_cast<std::size_t>(n_);
      }
      n = filter_within_reach(sx, sy, sz, pos, j0, std::min(j0 + lanes, end), reach_squared_i,
                              reach_squared_of, index_, dx_, dy_, dz_, r2_, n, key, key_below);
    }
    n_ = static_cast<int>(n);
  }

  // add() for the candidates [0, m) of the arrays with r2 < reach_squared, in their order:
  // with AVX-512 eight at a time, appended to the buffer as filter_within_reach appends
  // (append_kept; the same entries kept, so the same sum bitwise). With add() one at
  // a time, density_sum's own code (mostly this copy) was 4.4 % of the one-thread 64^3 Sedov
  // profile; it is 3.7 % with this (docs/performance.md, 2026-12-22 night).
  template <class Pair>
  void add_candidates(std::size_t i, const std::uint32_t* index, const double* dx,
                      const double* dy, const double* dz, const double* r2, std::size_t m,
                      double reach_squared, Pair& pair) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
    const __m512d reach = _mm512_set1_pd(reach_squared);
    std::size_t n = static_cast<std::size_t>(n_);
    for (std::size_t k0 = 0; k0 < m; k0 += lanes) {
      if (n > capacity - lanes) {
        n_ = static_cast<int>(n);
        flush_vectors(i, pair);
        n = static_cast<std::size_t>(n_);
      }
      const std::size_t count = std::min<std::size_t>(lanes, m - k0);
      const __mmask8 valid = static_cast<__mmask8>(count == 8 ? 0xFF : (1u << count) - 1u);
      const __m512d rr = _mm512_maskz_loadu_pd(valid, r2 + k0);
      const __mmask8 keep = _mm512_mask_cmp_pd_mask(valid, rr, reach, _CMP_LT_OQ);
      n = append_kept(keep, _mm256_maskz_loadu_epi32(valid, index + k0),
                      _mm512_maskz_loadu_pd(valid, dx + k0), _mm512_maskz_loadu_pd(valid, dy + k0),
                      _mm512_maskz_loadu_pd(valid, dz + k0), rr, index_, dx_, dy_, dz_, r2_, n);
    }
    n_ = static_cast<int>(n);
#else
    for (std::size_t k = 0; k < m; ++k)
      add(i, index[k], dx[k], dy[k], dz[k], r2[k], r2[k] < reach_squared, pair);
#endif
  }

  template <class Pair>
  Sum total(std::size_t i, Pair& pair) {
    // Pad to whole vectors with i itself far away: such a pair adds exactly zero.
    const int padded = (n_ + lanes - 1) / lanes * lanes;
    for (int k = n_; k < padded; ++k) {
      index_[k] = static_cast<std::uint32_t>(i);
      dx_[k] = dy_[k] = dz_[k] = 0.0;
      r2_[k] = std::numeric_limits<double>::max();
    }
    n_ = padded;
    flush_vectors(i, pair);
    Sum total{};
    for (int l = 0; l < lanes; ++l) accumulate(total, lane_partial(l));
    return total;
  }

 private:
  // Runs the pairs of the buffer's whole vectors and moves the rest (fewer than `lanes`) to
  // its front: neighbour k of the whole sum always goes to lane k % lanes.
  template <class Pair>
  void flush_vectors(std::size_t i, Pair& pair) {
    const int whole = n_ / lanes * lanes;
    alignas(64) double partial[sum_fields][lanes];  // local: no aliasing with the particles
    std::memcpy(partial, partial_, sizeof partial);
    for (int k0 = 0; k0 < whole; k0 += lanes)
#pragma GCC unroll 1  // unrolled, the lanes would be left to the (failing) SLP vectoriser
      for (int l = 0; l < lanes; ++l) {
        const int k = k0 + l;
        std::array<double, sum_fields> fields;
        for (int f = 0; f < sum_fields; ++f) fields[f] = partial[f][l];
        Sum acc = std::bit_cast<Sum>(fields);
        accumulate(acc, pair(i, std::size_t{index_[k]},
                             PairSeparation{dx_[k], dy_[k], dz_[k], r2_[k]}));
        fields = std::bit_cast<std::array<double, sum_fields>>(acc);
        for (int f = 0; f < sum_fields; ++f) partial[f][l] = fields[f];
      }
    std::memcpy(partial_, partial, sizeof partial);
    for (int k = whole; k < n_; ++k) {
      index_[k - whole] = index_[k];
      dx_[k - whole] = dx_[k];
      dy_[k - whole] = dy_[k];
      dz_[k - whole] = dz_[k];
      r2_[k - whole] = r2_[k];
    }
    n_ -= whole;
  }

  static constexpr int room = capacity + lanes + static_cast<int>(filter_slack);
  alignas(64) std::uint32_t index_[room];
  alignas(64) double dx_[room], dy_[room], dz_[room], r2_[room];
  static constexpr int sum_fields = static_cast<int>(sizeof(Sum) / sizeof(double));
  static_assert(sizeof(Sum) == sum_fields * sizeof(double) &&
                std::is_trivially_copyable_v<Sum>, "Sum must be a plain struct of doubles");
  // Lane l's partial sum as a Sum.
  Sum lane_partial(int l) const {
    std::array<double, sum_fields> fields;
    for (int f = 0; f < sum_fields; ++f) fields[f] = partial_[f][l];
    return std::bit_cast<Sum>(fields);
  }
  alignas(64) double partial_[sum_fields][lanes] = {};
  int n_ = 0;
};

// Which entries of a leaf's neighbour list a walk tests: all of them, or those a walk earlier
// in the step recorded (ListedEntries), by their indices in the list, in its order.
struct AllEntries {};
using SomeEntries = std::span<const std::uint32_t>;

// The callers' per-entry lambdas are forced inline too: left out of line (as GCC left the
// force walk's), each entry paid a call with a 64-byte-aligned frame, and the 64^3 Sedov run
// took 3.7 % longer (docs/performance.md, 2026-12-22).
template <class Entries, class F>
[[gnu::always_inline]] inline void for_each_entry(const Entries& entries, std::size_t n, F&& f) {
  if constexpr (std::is_same_v<Entries, AllEntries>) {
    for (std::size_t k = 0; k < n; ++k) f(k);
  } else {
    for (const std::uint32_t k : entries) f(std::size_t{k});
  }
}

// The entries of a particle's neighbour list whose leaves may come within its reach later in
// the same step, once the ghosts have set every h: those whose current box is nearer than
// max(bound_squared_i, bound_squared_of[leaf]), bounds on the squared reaches that hold until
// the next rebuild (the caller's: for the particle, its leaf's planned radius; for a leaf,
// its own). The density's walk, which tests every entry anyway, records them
// (for_each_leaf_in_reach); the force's walk and the limiter's push then test only those,
// about 21 of 56 entries in the 64^3 Sedov blast (docs/performance.md). The boxes do not
// change between the walks (the drift is over), so each recorded walk visits exactly the
// leaves a full one would.
struct ListedEntries {
  double bound_squared_i = 0;
  const double* bound_squared_of = nullptr;  // per leaf
  std::uint32_t* index = nullptr;            // room for the whole list
  std::size_t size = 0;
};

// The leaves of a neighbour list (a leaf's: all its entries, or those given) that particle i
// may reach: f(sx, sy, sz, other) for each, (sx, sy, sz) being i's position relative to that
// leaf's periodic image. A leaf is skipped when `visit_key` leaves it out, or when its current
// box is at least max(reach_squared_i, the leaf's largest reach squared) away (symmetric
// interactions) or reach_squared_i away (one-sided ones). With `later` (and no visit_key), the
// entries within its bounds are recorded into it.
template <class Entries, class F>
inline void for_each_leaf_in_reach(const CellTree& tree,
                                   std::span<const LeafNeighbour> neighbours,
                                   const Entries& entries, std::size_t i, PositionView pos,
                                   double reach_squared_i, const LeafExtents& extents, F&& f,
                                   ListedEntries* later = nullptr) {
  const double xi = pos.x[i], yi = pos.y[i], zi = pos.z[i];
  const auto leaves = tree.leaves();
  for_each_entry(entries, neighbours.size(), [&](std::size_t k) __attribute__((always_inline)) {
    const LeafNeighbour& nb = neighbours[k];
    if (extents.visit_key && !(extents.visit_key[nb.leaf] < extents.visit_below)) return;
    const double sx = xi - nb.shift[0], sy = yi - nb.shift[1], sz = zi - nb.shift[2];
    const double leaf_limit =
        extents.max_reach_squared
            ? std::max(reach_squared_i, extents.max_reach_squared[nb.leaf])
            : reach_squared_i;
    const double d2 = point_box_distance_squared(sx, sy, sz, extents.box[nb.leaf]);
    if (later) {  // written always, kept if within the bounds: no branch to mispredict
      later->index[later->size] = static_cast<std::uint32_t>(k);
      later->size +=
          d2 < std::max(later->bound_squared_i, later->bound_squared_of[nb.leaf]) ? 1 : 0;
    }
    if (d2 >= leaf_limit) return;
    f(sx, sy, sz, leaves[nb.leaf]);
  });
}

// Sum over the neighbours of one particle i (in `leaf`) of pair(i, j, separation). Candidates
// from the leaf's neighbour list are first filtered by distance into LaneSums' buffer, so the
// pair function runs on neighbours only; the buffer is flushed in candidate order,
// so the sum is the same as a plain sequential one. Always inlined into its caller (as is
// gather_candidates): left to GCC's heuristics, whether the force loop's gather was inlined
// changed with unrelated edits, and the 64^3 Sedov run's wall time by 2.6 %
// (docs/performance.md).
// `neighbours` is the neighbour list of i's leaf, `entries` those of its entries to test
// (AllEntries, or those a walk earlier in the step recorded).
template <class Sum, class Entries, class Pair>
[[gnu::always_inline]] inline Sum gather_particle(const CellTree& tree,
                                                  std::span<const LeafNeighbour> neighbours,
                                                  const Entries& entries, std::size_t i,
                                                  PositionView pos, const Reach& reach,
                                                  const LeafExtents& extents, Pair&& pair) {
  LaneSums<Sum> sums;
  for_each_leaf_in_reach(tree, neighbours, entries, i, pos, reach.squared_i, extents,
                         [&](double sx, double sy, double sz, const Leaf& other) {
                           sums.add_within_reach(i, sx, sy, sz, pos, other.begin, other.end,
                                                 reach.squared_i, reach.squared_of,
                                                 extents.particle_key, extents.visit_below,
                                                 pair);
                         });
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

  // Room for at least `room` entries (grown at least twofold; the kept entries stay).
  void make_room(std::size_t room) {
    if (index.size() >= room) return;
    const std::size_t grown = std::max(room, 2 * index.size());
    index.resize(grown);
    dx.resize(grown);
    dy.resize(grown);
    dz.resize(grown);
    r2.resize(grown);
  }
};

// The entries of a leaf's neighbour list that some point of the leaf's current box may find
// nearer than max(bound_squared, bound_squared_of[leaf]), in the list's order, with the data
// their tests read (the shift, the other leaf's current box and bound) copied into arrays, so
// that the walk of each particle of the leaf (for_each_leaf_in_reach below) tests them in one
// vectorised loop instead of one entry at a time through the other leaf's index. The box-to-
// box distance is at most that from any point in the box, also in floating point (the same
// subtractions, of coordinates at least as near; `rounding` covers a sum of squares
// contracted differently), so the walks visit and record what walks over the whole list
// would (a few more recorded entries at most, within rounding), for particles in the box
// with reaches and bounds up to these. The density task fills one per leaf with several
// active particles; in the 64^3 Sedov blast it keeps 83 % of the entries, and the density
// walks took 5 % less of the run's time (docs/performance.md, 2026-12-22).
class NearEntries {
 public:
  static constexpr double rounding = 1.0 + 1e-9;

  void fill(std::span<const LeafNeighbour> neighbours, const BoundingBox& box,
            const BoundingBox* boxes, double bound_squared, const double* bound_squared_of) {
    const std::size_t room = neighbours.size() + 1;
    if (entry_.size() < room) {
      entry_.resize(room);
      visit_.resize(room);
      leaf_.resize(room);
      for (auto* a : {&shift_x_, &shift_y_, &shift_z_, &lo_x_, &lo_y_, &lo_z_, &hi_x_, &hi_y_,
                      &hi_z_, &bound_of_, &d2_})
        a->resize(room);
    }
    std::size_t n = 0;
    for (std::size_t k = 0; k < neighbours.size(); ++k) {
      const LeafNeighbour& nb = neighbours[k];
      const BoundingBox& b = boxes[nb.leaf];
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        const double gap = std::max({0.0, b.lo[d] - (box.hi[d] - nb.shift[d]),
                                     (box.lo[d] - nb.shift[d]) - b.hi[d]});
        d2 += gap * gap;
      }
      const double bound = std::max(bound_squared, bound_squared_of[nb.leaf]);
      // Written always, kept if near: no branch to mispredict.
      entry_[n] = static_cast<std::uint32_t>(k);
      leaf_[n] = nb.leaf;
      shift_x_[n] = nb.shift[0];
      shift_y_[n] = nb.shift[1];
      shift_z_[n] = nb.shift[2];
      lo_x_[n] = b.lo[0];
      lo_y_[n] = b.lo[1];
      lo_z_[n] = b.lo[2];
      hi_x_[n] = b.hi[0];
      hi_y_[n] = b.hi[1];
      hi_z_[n] = b.hi[2];
      bound_of_[n] = bound_squared_of[nb.leaf];
      n += d2 < rounding * bound ? 1 : 0;
    }
    size_ = n;
  }

  // The leaves of these entries that particle i (in the box) reaches, r^2 < reach_squared,
  // for a one-sided interaction: f(sx, sy, sz, other) for each, as for_each_leaf_in_reach
  // gives them; with `later`, the entries within its bounds are recorded into it.
  template <class F>
  void for_each_leaf_in_reach(const CellTree& tree, std::size_t i, PositionView pos,
                              double reach_squared, F&& f, ListedEntries* later) {
    const double xi = pos.x[i], yi = pos.y[i], zi = pos.z[i];
    const std::size_t n = size_;
    double* const d2 = d2_.data();
    // The distances as point_box_distance_squared computes them, vectorised by the compiler.
    const double *sx = shift_x_.data(), *sy = shift_y_.data(), *sz = shift_z_.data();
    const double *lx = lo_x_.data(), *ly = lo_y_.data(), *lz = lo_z_.data();
    const double *hx = hi_x_.data(), *hy = hi_y_.data(), *hz = hi_z_.data();
    for (std::size_t k = 0; k < n; ++k) {
      const double px = xi - sx[k], py = yi - sy[k], pz = zi - sz[k];
      const double dx = std::max(std::max(0.0, lx[k] - px), px - hx[k]);
      const double dy = std::max(std::max(0.0, ly[k] - py), py - hy[k]);
      const double dz = std::max(std::max(0.0, lz[k] - pz), pz - hz[k]);
      d2[k] = dx * dx + dy * dy + dz * dz;
    }
    if (later) {
      const double bound_i = rounding * later->bound_squared_i;
      const double* bound_of = bound_of_.data();
      for (std::size_t k = 0; k < n; ++k) {
        later->index[later->size] = entry_[k];
        later->size += d2[k] < std::max(bound_i, rounding * bound_of[k]) ? 1 : 0;
      }
    }
    const double limit = rounding * reach_squared;
    const auto leaves = tree.leaves();
    std::uint32_t* const visit = visit_.data();
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k) {
      visit[m] = static_cast<std::uint32_t>(k);
      m += d2[k] < limit ? 1 : 0;
    }
    // The positions of the next leaf to visit are fetched while this one is filtered: a
    // leaf's particles are contiguous, but each leaf starts a new stream that the hardware
    // prefetchers have not seen (3 % of the 64^3 Sedov run, docs/performance.md).
    auto prefetch = [&](std::size_t v) {
      const Leaf& o = leaves[leaf_[visit[v]]];
      for (std::int32_t j = o.begin; j < o.end; j += 8) {
        __builtin_prefetch(pos.x + j);
        __builtin_prefetch(pos.y + j);
        __builtin_prefetch(pos.z + j);
      }
    };
    if (m > 0) prefetch(0);
    for (std::size_t v = 0; v < m; ++v) {
      if (v + 1 < m) prefetch(v + 1);
      const std::size_t k = visit[v];
      f(xi - sx[k], yi - sy[k], zi - sz[k], leaves[leaf_[k]]);
    }
  }

  std::size_t size() const { return size_; }

 private:
  std::vector<std::uint32_t> entry_, visit_;
  std::vector<std::int32_t> leaf_;
  std::vector<double> shift_x_, shift_y_, shift_z_, lo_x_, lo_y_, lo_z_, hi_x_, hi_y_, hi_z_;
  std::vector<double> bound_of_, d2_;
  std::size_t size_ = 0;
};

// With `later`, the entries of the list within its bounds are recorded too (ListedEntries).
// `entries` are those of the leaf's list to test: AllEntries, or a NearEntries* filled for the
// leaf with bounds up to reach_squared and later's.
template <class Entries = AllEntries>
inline void collect_candidates(const CellTree& tree, const Leaf& leaf, std::size_t i,
                               PositionView pos, double reach_squared, const BoundingBox* boxes,
                               NeighbourCandidates& out, ListedEntries* later = nullptr,
                               const Entries& entries = {}) {
  out.size = 0;
  out.reach_squared = reach_squared;
  auto collect = [&](double sx, double sy, double sz, const Leaf& other) {
    out.make_room(out.size + static_cast<std::size_t>(other.end - other.begin) + filter_slack);
    out.size = filter_within_reach(sx, sy, sz, pos, other.begin, other.end, reach_squared,
                                   nullptr, out.index.data(), out.dx.data(), out.dy.data(),
                                   out.dz.data(), out.r2.data(), out.size);
  };
  if constexpr (std::is_same_v<Entries, NearEntries*>)
    entries->for_each_leaf_in_reach(tree, i, pos, reach_squared, collect, later);
  else
    for_each_leaf_in_reach(tree, tree.leaf_neighbours(leaf), entries, i, pos, reach_squared,
                           LeafExtents{boxes}, collect, later);
}

// gather_particle, and in the same walk over the neighbour list the collection into `out` of
// a second, sparser set of neighbours for a later sum: the particles j of the leaves n that
// collect_leaf(n) admits with r2 < max(collect.squared_i, collect.squared_of[j]) and
// key[j] < key_below. Each leaf's box is tested once for both, and its particles' positions
// are read while they are in cache. `out` holds what gather_particle with the collection's
// reach, leaves and keys would sum over, in its order, so gather_candidates over it with an
// infinite reach gives that sum bitwise (the neighbour-consistent kick's, which this saves a
// second walk: docs/performance.md).
template <class Sum, class Entries, class Pair, class CollectLeaf>
[[gnu::always_inline]] inline Sum gather_particle_and_collect(
    const CellTree& tree, std::span<const LeafNeighbour> neighbours, const Entries& entries,
    std::size_t i, PositionView pos, const Reach& reach, const LeafExtents& extents,
    Pair&& pair, const Reach& collect, CollectLeaf&& collect_leaf, const double* key,
    double key_below, NeighbourCandidates& out) {
  LaneSums<Sum> sums;
  out.size = 0;
  out.reach_squared = -1.0;  // filtered by keys too: not the candidates of any one-sided reach
  const double xi = pos.x[i], yi = pos.y[i], zi = pos.z[i];
  const auto leaves = tree.leaves();
  for_each_entry(entries, neighbours.size(), [&](std::size_t k) __attribute__((always_inline)) {
    const LeafNeighbour& nb = neighbours[k];
    const double sx = xi - nb.shift[0], sy = yi - nb.shift[1], sz = zi - nb.shift[2];
    const double leaf_max = extents.max_reach_squared ? extents.max_reach_squared[nb.leaf] : 0.0;
    const double d2 = point_box_distance_squared(sx, sy, sz, extents.box[nb.leaf]);
    const Leaf& other = leaves[nb.leaf];
    const bool visit = !extents.visit_key || extents.visit_key[nb.leaf] < extents.visit_below;
    if (visit && d2 < std::max(reach.squared_i, leaf_max))
      sums.add_within_reach(i, sx, sy, sz, pos, other.begin, other.end, reach.squared_i,
                            reach.squared_of, extents.particle_key, extents.visit_below, pair);
    if (d2 < std::max(collect.squared_i, leaf_max) && collect_leaf(nb.leaf)) {
      out.make_room(out.size + static_cast<std::size_t>(other.end - other.begin) +
                    filter_slack);
      out.size = filter_within_reach(sx, sy, sz, pos, other.begin, other.end, collect.squared_i,
                                     collect.squared_of, out.index.data(), out.dx.data(),
                                     out.dy.data(), out.dz.data(), out.r2.data(), out.size, key,
                                     key_below);
    }
  });
  return sums.total(i, pair);
}

// gather_particle for a one-sided reach (Reach{reach_squared}, reach_squared at most the
// candidates' own) over collected candidates.
template <class Sum, class Pair>
[[gnu::always_inline]] inline Sum gather_candidates(const NeighbourCandidates& candidates,
                                                    std::size_t i, double reach_squared,
                                                    Pair&& pair) {
  LaneSums<Sum> sums;
  sums.add_candidates(i, candidates.index.data(), candidates.dx.data(), candidates.dy.data(),
                      candidates.dz.data(), candidates.r2.data(), candidates.size, reach_squared,
                      pair);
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
