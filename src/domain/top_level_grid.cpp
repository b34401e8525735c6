// Top-level grid geometry.
#include "domain/top_level_grid.hpp"

#include <algorithm>
#include <cmath>

namespace kestrel {

TopLevelGrid TopLevelGrid::make(const Box& box, double min_cell_size, int max_cells_per_dim) {
  TopLevelGrid g;
  for (int d = 0; d < 3; ++d) {
    int n = 1;
    if (d < box.dimension) {
      const double fit = min_cell_size > 0.0 ? std::floor(box.size[d] / min_cell_size)
                                             : static_cast<double>(max_cells_per_dim);
      n = static_cast<int>(std::clamp(fit, 1.0, static_cast<double>(max_cells_per_dim)));
    }
    g.n_[d] = n;
    g.width_[d] = box.size[d] / n;
  }
  return g;
}

int TopLevelGrid::cell_index(double x, double y, double z) const {
  const std::array<double, 3> p{x, y, z};
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d)
    c[d] = std::clamp(static_cast<int>(std::floor(p[d] / width_[d])), 0, n_[d] - 1);
  return (c[0] * n_[1] + c[1]) * n_[2] + c[2];
}

std::array<int, 3> TopLevelGrid::cell_coordinates(int cell) const {
  return {cell / (n_[1] * n_[2]), (cell / n_[2]) % n_[1], cell % n_[2]};
}

std::array<double, 3> TopLevelGrid::centre(int cell) const {
  const auto [i, j, k] = cell_coordinates(cell);
  return {(i + 0.5) * width_[0], (j + 0.5) * width_[1], (k + 0.5) * width_[2]};
}

}  // namespace kestrel
