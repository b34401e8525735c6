// The per-particle state of the SPH scheme, allocated only when a scene enables hydrodynamics.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/output_field.hpp"
#include "core/timeline.hpp"

namespace kestrel {

// Structure of arrays, indexed like GasParticles. The integrated velocity and internal energy
// (GasParticles::vx.., u) are kicked; the loops read the predicted ones here, so that a kick
// never races a neighbour's read.
struct SphFields {
  // Predicted to the current time by the drift (read by the neighbour loops).
  std::vector<double> vx_pred, vy_pred, vz_pred;  // velocity
  std::vector<double> u_pred;                     // internal energy per unit mass
  // Written by the density loop and the ghost.
  std::vector<double> rho;        // density
  std::vector<double> drho_dh;    // d rho / d h at fixed positions (Newton iteration on h)
  std::vector<double> omega;      // grad-h factor Omega (Springel & Hernquist 2002 eq. 8)
  std::vector<double> div_v;      // velocity divergence
  std::vector<double> curl_v;     // |curl v|
  std::vector<std::int32_t> neighbours;  // particles inside the kernel support (incl. itself)
  std::vector<double> P;          // pressure
  std::vector<double> c;          // sound speed
  std::vector<double> balsara;    // Balsara (1995) switch in [0, 1]
  std::vector<double> pressure_term;  // P / (Omega rho^2), the force loop's per-particle factor
  std::vector<double> support_squared;  // H^2 = (gamma h)^2, the force loop's reach
  std::vector<double> h_inv;            // 1/h, so the force pairs need no division for it
  // div v of the particle's previous density loop, and d(div v)/dt between its last two (the
  // drift's prediction of h, and SPHENIX's viscosity switch).
  std::vector<double> div_v_previous, div_v_rate;
  // Written by the force loop.
  std::vector<double> ax, ay, az;  // hydrodynamic acceleration
  std::vector<double> du_dt;       // d u / d t
  std::vector<double> v_sig;       // largest signal velocity with a neighbour
  // XSPH velocity correction per unit epsilon (allocated only for SPH:xsph_epsilon > 0).
  std::vector<double> xsph_x, xsph_y, xsph_z;
  // Bookkeeping for rebuilds: distance drifted since the last rebuild (an upper bound).
  std::vector<double> drift_since_rebuild;
  // The particle's own step on the integer timeline: [ti_begin, ti_end], in bin time_bin
  // (ti_end - ti_begin = 2^time_bin unless the time-step limiter shortened the step).
  std::vector<IntegerTime> ti_begin, ti_end;
  std::vector<TimeBin> time_bin;
  // The time-step limiter's (allocated only with it; empty otherwise). Written by the force
  // loop: the smallest bin among the particle's neighbours, and the largest among its sleeping
  // ones (their steps do not end now). And the bin of the active neighbour that wakes the
  // particle this step (max_time_bin + 1: none), lowered by the active neighbours' time-step
  // tasks and taken by the particle's limiter task.
  std::vector<TimeBin> min_neighbour_bin, max_neighbour_bin, wake_bin;
  // Position correction owed by a limiter wake-up, applied by the next drift (a wake-up
  // changes the half-step velocity the earlier part of the step was drifted with).
  std::vector<double> pending_dx, pending_dy, pending_dz;
  // The SPHENIX switches (allocated only for SPH:scheme: sphenix; empty otherwise).
  std::vector<double> alpha_visc;      // viscosity alpha (ghost)
  std::vector<double> alpha_diff;      // conduction alpha_D (ghost)
  std::vector<double> laplace_u;       // Laplacian of u (density loop, finished by the ghost)
  std::vector<double> alpha_visc_max_neighbours;  // largest alpha among neighbours (force)
  // Gravity on the gas (allocated only when the scene has gravity; empty otherwise): the
  // gravitational acceleration at the particle's last force, set by the gravity solver before
  // the step and added to the hydrodynamic one by the force loop (ax, ay, az above then hold
  // the total), and the particle's index in the initial conditions (the gravity solver's key).
  std::vector<double> gravity_ax, gravity_ay, gravity_az;
  std::vector<std::uint32_t> ic_index;
  // The neighbour-consistent kick (allocated only with individual steps and
  // TimeIntegration:neighbour_consistent_kick; empty otherwise): the particle's own force
  // factors as its neighbours read them during the step that ends (those of its previous
  // density loop, saved by its drift when the step ends), and the correction of its second
  // half kick that the force loop finds from them (docs/physics.md).
  std::vector<double> seen_h_inv, seen_pressure_term, seen_rho, seen_c, seen_balsara, seen_P,
      seen_alpha_visc, seen_alpha_diff;
  std::vector<double> kick_correction_ax, kick_correction_ay, kick_correction_az,
      kick_correction_du_dt;

  template <class F>
  void for_each_array(F&& f) {
    for_each_base_array(f);
    for_each_limiter_array(f);
    for_each_xsph_array(f);
    for_each_switch_array(f);
    for_each_gravity_array(f);
    for_each_kick_array(f);
  }
  // The arrays of every scheme and setting.
  template <class F>
  void for_each_base_array(F&& f) {
    f(vx_pred); f(vy_pred); f(vz_pred); f(u_pred); f(rho); f(drho_dh); f(omega); f(div_v);
    f(curl_v); f(neighbours); f(P); f(c); f(balsara); f(pressure_term); f(support_squared);
    f(h_inv); f(div_v_previous); f(div_v_rate); f(ax); f(ay); f(az); f(du_dt); f(v_sig);
    f(drift_since_rebuild); f(ti_begin); f(ti_end); f(time_bin);
    f(pending_dx); f(pending_dy); f(pending_dz);
  }
  template <class F>
  void for_each_limiter_array(F&& f) {
    f(min_neighbour_bin); f(max_neighbour_bin); f(wake_bin);
  }
  template <class F>
  void for_each_xsph_array(F&& f) {
    f(xsph_x); f(xsph_y); f(xsph_z);
  }
  template <class F>
  void for_each_switch_array(F&& f) {
    f(alpha_visc); f(alpha_diff); f(laplace_u); f(alpha_visc_max_neighbours);
  }
  template <class F>
  void for_each_gravity_array(F&& f) {
    f(gravity_ax); f(gravity_ay); f(gravity_az); f(ic_index);
  }
  template <class F>
  void for_each_kick_array(F&& f) {
    f(seen_h_inv); f(seen_pressure_term); f(seen_rho); f(seen_c); f(seen_balsara); f(seen_P);
    f(seen_alpha_visc); f(seen_alpha_diff);
    f(kick_correction_ax); f(kick_correction_ay); f(kick_correction_az);
    f(kick_correction_du_dt);
  }
  // Every array, the SPHENIX switches only `with_switches`, the gravity arrays only
  // `with_gravity`, the neighbour-consistent kick's only `with_consistent_kick`, XSPH's only
  // `with_xsph`, the time-step limiter's only `with_limiter`.
  void resize(std::size_t n, bool with_switches = false, bool with_gravity = false,
              bool with_consistent_kick = false, bool with_xsph = false,
              bool with_limiter = false) {
    // A disabled group's arrays are never allocated: zeroing them faulted their pages in for
    // nothing (64^3 Sedov, no gravity or XSPH: 3,300 of the start-up's 56,000 page faults).
    const auto to_n = [n](auto& a) { a.resize(n); };
    const auto empty = [](auto& a) { a = {}; };
    for_each_base_array(to_n);
    with_limiter ? for_each_limiter_array(to_n) : for_each_limiter_array(empty);
    with_xsph ? for_each_xsph_array(to_n) : for_each_xsph_array(empty);
    with_switches ? for_each_switch_array(to_n) : for_each_switch_array(empty);
    with_gravity ? for_each_gravity_array(to_n) : for_each_gravity_array(empty);
    with_consistent_kick ? for_each_kick_array(to_n) : for_each_kick_array(empty);
  }
  bool has_switches() const { return !alpha_visc.empty(); }
  bool has_gravity() const { return !gravity_ax.empty(); }
  std::size_t size() const { return rho.size(); }
};

// The scheme's snapshot fields (SWIFT's names where the quantity is the same), views of `s`'s
// arrays; HydroAccelerations from `hydro_acceleration` (the hydrodynamic part of s.ax, s.ay,
// s.az, which hold gravity's too when it is on).
inline std::vector<OutputField> sph_output_fields(
    const SphFields& s, const std::array<std::span<const double>, 3>& hydro_acceleration) {
  std::vector<OutputField> f;
  f.push_back({.name = "Densities", .description = "Co-moving mass densities of the particles",
               .dimensions = dimension::density, .a_exponent = -3.0f,
               .real_components = {s.rho}});
  f.push_back({.name = "Pressures", .description = "Co-moving pressures of the particles",
               .dimensions = dimension::pressure, .a_exponent = -5.0f,
               .real_components = {s.P}});
  f.push_back({.name = "SoundSpeeds", .description = "Sound speeds of the particles",
               .dimensions = dimension::velocity, .real_components = {s.c}});
  f.push_back({.name = "HydroAccelerations",
               .description = "Accelerations of the particles from the hydrodynamic forces "
                              "(pressure and artificial viscosity)",
               .dimensions = dimension::acceleration,
               .real_components = {hydro_acceleration[0], hydro_acceleration[1],
                                   hydro_acceleration[2]}});
  f.push_back({.name = "InternalEnergyRates",
               .description = "Rates of change of the thermal energy per unit mass",
               .dimensions = dimension::energy_per_mass_rate,
               .real_components = {s.du_dt}});
  f.push_back({.name = "VelocityDivergences",
               .description = "Local velocity divergence field around the particles",
               .dimensions = dimension::frequency, .real_components = {s.div_v}});
  f.push_back({.name = "VelocityCurls",
               .description = "Magnitude of the local velocity curl around the particles",
               .dimensions = dimension::frequency, .real_components = {s.curl_v}});
  f.push_back({.name = "BalsaraSwitches",
               .description = "Balsara (1995) viscosity limiter of the particles",
               .dimensions = dimension::none, .real_components = {s.balsara}});
  f.push_back({.name = "GradHTerms",
               .description = "Grad-h correction factors Omega of the particles",
               .dimensions = dimension::none, .real_components = {s.omega}});
  if (s.has_switches()) {
    f.push_back({.name = "ViscosityParameters",
                 .description = "Artificial viscosity alpha of the particles (SPHENIX switch; "
                                "the Balsara factor is not included)",
                 .dimensions = dimension::none, .real_components = {s.alpha_visc}});
    f.push_back({.name = "DiffusionParameters",
                 .description = "Artificial conduction alpha_D of the particles (SPHENIX switch)",
                 .dimensions = dimension::none, .real_components = {s.alpha_diff}});
    f.push_back({.name = "LaplacianInternalEnergies",
                 .description = "Laplacian of the internal energy per unit mass, from the last "
                                "density loop",
                 .dimensions = dimension::energy_per_mass_per_area,
                 .real_components = {s.laplace_u}});
  }
  f.push_back({.name = "NumberOfNeighbours",
               .description = "Number of particles inside the kernel support (itself included)",
               .dimensions = dimension::none, .convertible_to_comoving = false,
               .int_values = s.neighbours});
  return f;
}

inline std::vector<OutputField> sph_output_fields(const SphFields& s) {
  return sph_output_fields(s, {s.ax, s.ay, s.az});
}

}  // namespace kestrel
