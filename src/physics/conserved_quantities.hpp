// Totals that a run must conserve: mass, energy, linear and angular momentum.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include "domain/particles.hpp"

namespace kestrel {

struct ConservedQuantities {
  double mass_gas = 0, mass_dark_matter = 0, mass_stars = 0;
  double kinetic_energy = 0;
  double internal_energy = 0;
  double potential_energy = 0;  // self-gravity and external potentials (0 without gravity)
  std::array<double, 3> momentum{0, 0, 0};
  std::array<double, 3> angular_momentum{0, 0, 0};  // about the origin
  double total_energy() const { return kinetic_energy + internal_energy + potential_energy; }
  double total_mass() const { return mass_gas + mass_dark_matter + mass_stars; }
};

// One particle's share of the totals: what the sums read of it.
struct ParticleState {
  double mass, x, y, z, vx, vy, vz;
  double u = 0;  // internal energy per unit mass (gas)
};

// The totals are summed in blocks of a fixed number of particles, and the blocks' sums added
// in index order, so that a caller may sum the blocks in parallel and get the same totals,
// bitwise, for any thread count (the SPH solver's statistics do: summed serially they took
// 1.4 % of the 64^3 Sedov blast's run on 2 threads, and would be its largest serial part on
// more; docs/performance.md).
inline constexpr std::size_t totals_block_size = 8192;

// One block's sums.
struct BlockTotals {
  double mass = 0, kinetic_energy = 0, internal_energy = 0;
  std::array<double, 3> momentum{0, 0, 0}, angular_momentum{0, 0, 0};
};

inline std::size_t totals_blocks(std::size_t n) {
  return (n + totals_block_size - 1) / totals_block_size;
}

// The sums over block b of particles 0..n-1, `particle(i)` giving particle i's ParticleState.
template <class Particle>
BlockTotals block_totals(std::size_t b, std::size_t n, Particle&& particle) {
  BlockTotals s;
  const std::size_t end = std::min(n, (b + 1) * totals_block_size);
  for (std::size_t i = b * totals_block_size; i < end; ++i) {
    const ParticleState p = particle(i);
    const double m = p.mass;
    s.mass += m;
    s.kinetic_energy += 0.5 * m * (p.vx * p.vx + p.vy * p.vy + p.vz * p.vz);
    s.momentum[0] += m * p.vx;
    s.momentum[1] += m * p.vy;
    s.momentum[2] += m * p.vz;
    s.angular_momentum[0] += m * (p.y * p.vz - p.z * p.vy);
    s.angular_momentum[1] += m * (p.z * p.vx - p.x * p.vz);
    s.angular_momentum[2] += m * (p.x * p.vy - p.y * p.vx);
    s.internal_energy += m * p.u;
  }
  return s;
}

// Adds one block's sums to `q` and its mass to `mass` (blocks in index order).
inline void add_block(const BlockTotals& s, ConservedQuantities& q, double& mass) {
  mass += s.mass;
  q.kinetic_energy += s.kinetic_energy;
  q.internal_energy += s.internal_energy;
  for (int d = 0; d < 3; ++d) {
    q.momentum[d] += s.momentum[d];
    q.angular_momentum[d] += s.angular_momentum[d];
  }
}

// The totals of particles 0..n-1, added to `q`; returns their mass. A solver that predicts
// its particles to an output time sums them this way without a copy.
template <class Particle>
double add_totals(std::size_t n, Particle&& particle, ConservedQuantities& q) {
  double mass = 0;
  for (std::size_t b = 0; b < totals_blocks(n); ++b)
    add_block(block_totals(b, n, particle), q, mass);
  return mass;
}

inline double add_totals(const KinematicArrays& p, ConservedQuantities& q) {
  return add_totals(
      p.size(),
      [&](std::size_t i) {
        return ParticleState{p.mass[i], p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i]};
      },
      q);
}

inline double add_totals(const GasParticles& p, ConservedQuantities& q) {
  return add_totals(
      p.size(),
      [&](std::size_t i) {
        return ParticleState{p.mass[i], p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i],
                             p.u[i]};
      },
      q);
}

// The collisionless particles' totals added to `q` (which may hold the gas's).
inline void add_collisionless_totals(const ParticleStore& particles, ConservedQuantities& q) {
  q.mass_dark_matter = add_totals(particles.dark_matter, q);
  q.mass_stars = add_totals(particles.stars, q);
}

inline ConservedQuantities conserved_quantities(const ParticleStore& particles) {
  ConservedQuantities q;
  q.mass_gas = add_totals(particles.gas, q);
  add_collisionless_totals(particles, q);
  return q;
}

}  // namespace kestrel
