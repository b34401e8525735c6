// Totals that a run must conserve: mass, energy, linear and angular momentum.
#pragma once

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

// The totals of particles 0..n-1, `particle(i)` giving particle i's ParticleState, added to
// `q` in index order (so the result does not depend on the thread count); returns their mass.
// A solver that predicts its particles to an output time sums them here without a copy.
template <class Particle>
double add_totals(std::size_t n, Particle&& particle, ConservedQuantities& q) {
  double mass = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleState p = particle(i);
    const double m = p.mass;
    mass += m;
    q.kinetic_energy += 0.5 * m * (p.vx * p.vx + p.vy * p.vy + p.vz * p.vz);
    q.momentum[0] += m * p.vx;
    q.momentum[1] += m * p.vy;
    q.momentum[2] += m * p.vz;
    q.angular_momentum[0] += m * (p.y * p.vz - p.z * p.vy);
    q.angular_momentum[1] += m * (p.z * p.vx - p.x * p.vz);
    q.angular_momentum[2] += m * (p.x * p.vy - p.y * p.vx);
    q.internal_energy += m * p.u;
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
