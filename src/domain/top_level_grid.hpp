// The top-level grid of cells covering the box, and the counting sort of particles into it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "domain/box.hpp"
#include "domain/particles.hpp"

namespace kestrel {

class TopLevelGrid {
 public:
  // The finest grid with cells no smaller than `min_cell_size` along any evolved axis and at
  // most `max_cells_per_dim` cells per axis (Scheduler:max_top_level_cells). Axes beyond the
  // box's dimension get one cell.
  static TopLevelGrid make(const Box& box, double min_cell_size, int max_cells_per_dim);

  const std::array<int, 3>& cells_per_dim() const { return n_; }
  const std::array<double, 3>& cell_size() const { return width_; }
  int cell_count() const { return n_[0] * n_[1] * n_[2]; }

  // Row-major index (x slowest, as SWIFT orders its top-level cells).
  int cell_index(double x, double y, double z) const;
  // The cell's position (i, j, k) in the grid, the inverse of the row-major index.
  std::array<int, 3> cell_coordinates(int cell) const;
  std::array<double, 3> centre(int cell) const;

 private:
  std::array<int, 3> n_{1, 1, 1};
  std::array<double, 3> width_{1, 1, 1};
};

// Where each cell's particles of one type lie after sorting.
struct CellOccupancy {
  std::vector<std::int64_t> counts, offsets;
  std::vector<std::array<double, 3>> min_position, max_position;
};

// Stable counting sort of one particle type into the grid's cells; every array of `particles`
// is permuted. Positions must already lie inside the box.
template <class Particles>
CellOccupancy sort_into_cells(const TopLevelGrid& grid, Particles& particles) {
  const std::size_t n = particles.size();
  const int ncells = grid.cell_count();
  std::vector<int> cell_of(n);
  CellOccupancy occ;
  occ.counts.assign(ncells, 0);
  occ.offsets.assign(ncells, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = grid.cell_index(particles.x[i], particles.y[i], particles.z[i]);
    ++occ.counts[cell_of[i]];
  }
  for (int c = 1; c < ncells; ++c) occ.offsets[c] = occ.offsets[c - 1] + occ.counts[c - 1];
  std::vector<std::size_t> order(n);
  std::vector<std::int64_t> next = occ.offsets;
  for (std::size_t i = 0; i < n; ++i) order[static_cast<std::size_t>(next[cell_of[i]]++)] = i;
  permute(particles, order);

  constexpr double inf = 1e308;
  occ.min_position.assign(ncells, {inf, inf, inf});
  occ.max_position.assign(ncells, {-inf, -inf, -inf});
  for (int c = 0; c < ncells; ++c) {
    for (std::int64_t k = occ.offsets[c]; k < occ.offsets[c] + occ.counts[c]; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      const std::array<double, 3> p{particles.x[i], particles.y[i], particles.z[i]};
      for (int d = 0; d < 3; ++d) {
        occ.min_position[c][d] = std::min(occ.min_position[c][d], p[d]);
        occ.max_position[c][d] = std::max(occ.max_position[c][d], p[d]);
      }
    }
    if (occ.counts[c] == 0) occ.min_position[c] = occ.max_position[c] = grid.centre(c);
  }
  return occ;
}

}  // namespace kestrel
