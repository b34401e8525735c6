// Every kind of task, described once: its name, what it reads and writes. The list below is the
// single place a kind is added; the kind indices, names, timers and graph dump follow from it.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <type_traits>

namespace kestrel::task_kinds {

// Each descriptor: name (verb_object, as in the dump), the data it reads and writes.
struct DriftParticles {
  static constexpr std::string_view name = "drift_particles";
  static constexpr std::string_view reads = "velocities, accelerations of its cell";
  static constexpr std::string_view writes =
      "positions, predicted velocities/energies/densities, h of its cell";
};
struct ComputeDensity {
  static constexpr std::string_view name = "compute_density";
  static constexpr std::string_view reads = "positions, masses, predicted velocities of neighbours";
  static constexpr std::string_view writes = "h (iterated) and density sums of its active particles";
};
struct FinishDensity {  // the ghost
  static constexpr std::string_view name = "finish_density";
  static constexpr std::string_view reads = "density sums of its active particles";
  static constexpr std::string_view writes = "Omega, pressure, sound speed, switches of its active particles";
};
struct ComputeForce {
  static constexpr std::string_view name = "compute_force";
  static constexpr std::string_view reads = "density-loop results and time bins of neighbours";
  static constexpr std::string_view writes = "accelerations, du/dt, signal velocity of its active particles";
};
struct KickSecondHalf {
  static constexpr std::string_view name = "kick_second_half";
  static constexpr std::string_view reads = "accelerations, du/dt of its cell";
  static constexpr std::string_view writes = "velocities, internal energies of its active particles";
};
struct ComputeTimeStep {
  static constexpr std::string_view name = "compute_time_step";
  static constexpr std::string_view reads = "signal velocities, h, neighbours' smallest bin";
  static constexpr std::string_view writes = "time bins and step ends of its active particles";
};
struct KickFirstHalf {
  static constexpr std::string_view name = "kick_first_half";
  static constexpr std::string_view reads = "accelerations, du/dt of its cell";
  static constexpr std::string_view writes = "velocities, internal energies of its active particles";
};
struct LimitTimeStep {  // the wake-up of Saitoh & Makino (2009)
  static constexpr std::string_view name = "limit_time_step";
  static constexpr std::string_view reads = "new time bins of active neighbours";
  static constexpr std::string_view writes = "step ends, velocities of its woken particles";
};

// Self-gravity (tasks/gravity_forces_impl.hpp).
struct ComputeMultipoles {
  static constexpr std::string_view name = "compute_multipoles";
  static constexpr std::string_view reads = "positions, masses, softenings of its task node";
  static constexpr std::string_view writes = "centres of mass, sizes, multipoles (P2M, M2M) of its nodes";
};
struct DriftMultipoles {  // instead of ComputeMultipoles for a task node without active particles
  static constexpr std::string_view name = "drift_multipoles";
  static constexpr std::string_view reads = "mean velocities and velocity spreads of its nodes";
  static constexpr std::string_view writes = "centres of mass and radii of its nodes";
};
struct CombineTopMultipoles {
  static constexpr std::string_view name = "combine_top_multipoles";
  static constexpr std::string_view reads = "multipoles of the task nodes";
  static constexpr std::string_view writes = "multipoles of the nodes above them (M2M)";
};
struct GravityDirectSums {  // Gravity:direct
  static constexpr std::string_view name = "gravity_direct_sums";
  static constexpr std::string_view reads = "positions, masses, softenings of every particle";
  static constexpr std::string_view writes = "accelerations, potentials of its active particles";
};
struct GravityLongRange {
  static constexpr std::string_view name = "gravity_long_range";
  static constexpr std::string_view reads = "multipoles and particles of the tree but its near task nodes";
  static constexpr std::string_view writes = "local expansions (M2L) and M2P/P2P sums of its task node";
};
struct GravitySelf {
  static constexpr std::string_view name = "gravity_self";
  static constexpr std::string_view reads = "multipoles and particles of its task node";
  static constexpr std::string_view writes = "local expansions and P2P sums of its task node";
};
struct GravityPair {
  static constexpr std::string_view name = "gravity_pair";
  static constexpr std::string_view reads = "multipoles and particles of a near task node";
  static constexpr std::string_view writes = "local expansions and P2P sums of its task node";
};
struct GravityDownwardPass {
  static constexpr std::string_view name = "gravity_downward_pass";
  static constexpr std::string_view reads = "local expansions of its task node";
  static constexpr std::string_view writes = "accelerations, potentials of its active particles (L2L, L2P)";
};
struct KickGravity {
  static constexpr std::string_view name = "kick_gravity";
  static constexpr std::string_view reads = "accelerations of its task node";
  static constexpr std::string_view writes = "velocities, time bins of its active particles";
};

struct GravityDone {  // a join point without work
  static constexpr std::string_view name = "gravity_done";
  static constexpr std::string_view reads = "nothing (waits for every kick_gravity of the step)";
  static constexpr std::string_view writes = "nothing (the SPH kicks wait on it)";
};

template <class... Kinds>
struct KindList {
  static constexpr std::size_t size = sizeof...(Kinds);
  static constexpr std::array<std::string_view, size> names{Kinds::name...};
  static constexpr std::array<std::string_view, size> reads{Kinds::reads...};
  static constexpr std::array<std::string_view, size> writes{Kinds::writes...};

  template <class K>
  static constexpr int index_of() {
    constexpr std::array<bool, size> same{std::is_same_v<K, Kinds>...};
    for (std::size_t i = 0; i < size; ++i)
      if (same[i]) return static_cast<int>(i);
    return -1;
  }
};

// All task kinds, in the order of a step.
using All = KindList<DriftParticles, ComputeDensity, FinishDensity, ComputeForce, KickSecondHalf,
                     ComputeTimeStep, KickFirstHalf, LimitTimeStep, ComputeMultipoles,
                     DriftMultipoles, CombineTopMultipoles, GravityDirectSums,
                     GravityLongRange, GravitySelf, GravityPair, GravityDownwardPass, KickGravity,
                     GravityDone>;

template <class K>
inline constexpr int index = All::index_of<K>();

inline constexpr std::size_t count = All::size;
inline constexpr std::string_view name(int kind) { return All::names[static_cast<std::size_t>(kind)]; }

}  // namespace kestrel::task_kinds
