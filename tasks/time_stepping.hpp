// What the solvers share about time stepping: the settings of the integer timeline and what a
// step did.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/timeline.hpp"

namespace kestrel {

// How particles are stepped on the integer timeline.
struct TimeSteppingSettings {
  Timeline timeline{0.0, 1.0};
  double dt_min = 0.0;       // a particle needing a smaller step is a fatal error
  double dt_max = INFINITY;  // the largest step
  bool global_time_step = false;  // every particle in the smallest bin
  bool limiter = true;  // neighbours' bins differ by at most limiter_bins; sleeping ones are woken
  int limiter_bins = 2;  // log2 of TimeIntegration:time_step_limiter_ratio
  // A sleeping particle more than wake_up_bins above an active neighbour's new bin is woken
  // (log2 of TimeIntegration:time_step_limiter_wake_up_ratio; at most limiter_bins).
  int wake_up_bins = 1;
  // Individual steps: the second half kick takes each pair with a neighbour of shorter step
  // with the particle's own factors as that neighbour read them (TimeIntegration:
  // neighbour_consistent_kick).
  bool neighbour_consistent_kick = true;
};

// What the last step did.
struct StepStatistics {
  std::uint64_t active = 0;  // particles whose step ended (and that were updated)
  int min_bin = 0, max_bin = 0;  // smallest and largest bin of the steps that ended
  std::uint64_t interactions = 0;  // SPH: pairs inside the kernel support (density incl. the
                                   // ghost's iterations, and force); gravity: P2P pairs + M2L
  std::uint64_t woken = 0;   // particles whose step the limiter cut short
  bool rebuilt = false;
};

// Particles (by their index in a solver's order) with their position at some time and the
// velocity they drift with from then on: what one solver tells another that follows its
// particles (HydroSolver::take_changed_trajectories).
struct ParticleTrajectories {
  std::vector<std::uint32_t> index;
  std::vector<double> x, y, z;
  std::vector<double> wx, wy, wz;
  void clear() {
    for (auto* v : {&x, &y, &z, &wx, &wy, &wz}) v->clear();
    index.clear();
  }
};

}  // namespace kestrel
