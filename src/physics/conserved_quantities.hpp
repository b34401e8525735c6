// Totals that a run must conserve: mass, energy, linear and angular momentum.
#pragma once

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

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

// The totals of particles 0..n-1, `particle(i)` giving particle i's ParticleState, added to
// `q`; returns their mass. The particles are summed in blocks of a fixed size, in parallel
// (`particle` is called from several threads), and the blocks' sums added in index order, so
// the result depends on n and the particles alone, not on the thread count. A solver that
// predicts its particles to an output time sums them here without a copy. (Summed serially,
// the statistics of the 64^3 Sedov blast took 1.4 % of its run on 2 threads, and would be
// the run's largest serial part on more; docs/performance.md.)
inline constexpr std::size_t totals_block_size = 8192;

template <class Particle>
double add_totals(std::size_t n, Particle&& particle, ConservedQuantities& q) {
  struct Partial {
    double mass = 0, kinetic = 0, internal = 0;
    std::array<double, 3> momentum{0, 0, 0}, angular_momentum{0, 0, 0};
  };
  const std::size_t blocks = (n + totals_block_size - 1) / totals_block_size;
  std::vector<Partial> partial(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    Partial s;
    const std::size_t end = std::min(n, (b + 1) * totals_block_size);
    for (std::size_t i = b * totals_block_size; i < end; ++i) {
      const ParticleState p = particle(i);
      const double m = p.mass;
      s.mass += m;
      s.kinetic += 0.5 * m * (p.vx * p.vx + p.vy * p.vy + p.vz * p.vz);
      s.momentum[0] += m * p.vx;
      s.momentum[1] += m * p.vy;
      s.momentum[2] += m * p.vz;
      s.angular_momentum[0] += m * (p.y * p.vz - p.z * p.vy);
      s.angular_momentum[1] += m * (p.z * p.vx - p.x * p.vz);
      s.angular_momentum[2] += m * (p.x * p.vy - p.y * p.vx);
      s.internal += m * p.u;
    }
    partial[b] = s;
  });
  double mass = 0;
  for (const Partial& s : partial) {
    mass += s.mass;
    q.kinetic_energy += s.kinetic;
    q.internal_energy += s.internal;
    for (int d = 0; d < 3; ++d) {
      q.momentum[d] += s.momentum[d];
      q.angular_momentum[d] += s.angular_momentum[d];
    }
  }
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
