// Parameters of the SPH scheme and the equation of state (YAML sections `SPH` and `EoS`).
#pragma once

#include <limits>

#include "physics/kernels/kernel_choice.hpp"

namespace kestrel {

// The SPH scheme: both are density-energy SPH with grad-h terms (Price 2012); they differ in
// their dissipation.
//   classic  Monaghan (1992) artificial viscosity with fixed alpha and beta and the Balsara
//            (1995) switch; no artificial conduction (Gadget-2-like).
//   sphenix  the dissipation of SPHENIX (Borrow et al. 2022, MNRAS 511, 2367): the signal-
//            velocity viscosity (Monaghan 1997) with a per-particle alpha driven by the time
//            derivative of div v (a simplified Cullen & Dehnen 2010 switch) and the Balsara
//            switch, plus artificial conduction of internal energy (Price 2008) with a
//            per-particle alpha_D driven by the Laplacian of u and limited in viscous flows.
enum class SphScheme { classic, sphenix };

struct SphParameters {
  // The parameter file's default is sphenix; this struct's defaults are a consistent classic
  // set for code and tests. Change the scheme with set_scheme, which brings its defaults.
  SphScheme scheme = SphScheme::classic;
  KernelChoice kernel = KernelChoice::cubic_spline;
  double resolution_eta = 1.2348;  // h = eta (m/rho)^(1/nu); 1.2348 ~ 48 neighbours (M4, 3D)
  double CFL_condition = 0.1;
  double h_max = std::numeric_limits<double>::max();
  double h_min_ratio = 0.0;        // h_min = h_min_ratio * softening (with gravity)
  double h_tolerance = 1e-4;       // |dh|/h at which the ghost stops iterating
  // |dh|/h below which a Newton step on h is taken without another density sum, rho moving
  // with it to first order (docs/physics.md); 0: every step sums again.
  double h_tolerance_linearised = 1e-3;
  int max_ghost_iterations = 30;
  double max_volume_change = 1.4;  // h-change limit on the time step: (h'/h)^nu per step
  // classic: the fixed Monaghan (1992) alpha and beta (defaults 1 and 2).
  // sphenix: alpha is each particle's initial value (default 0.1) and beta the coefficient of
  // the approach speed in the signal velocity (default 3).
  double viscosity_alpha = 1.0;
  double viscosity_beta = 2.0;
  // sphenix only (defaults as in SWIFT's SPHENIX).
  double viscosity_alpha_min = 0.0;
  double viscosity_alpha_max = 2.0;
  double viscosity_length = 0.05;  // decay rate of alpha in units of c/H
  double diffusion_alpha = 0.0;    // initial alpha_D
  double diffusion_beta = 1.0;     // growth rate of alpha_D from H lap(u) / sqrt(u)
  double diffusion_alpha_min = 0.0;
  double diffusion_alpha_max = 1.0;
  bool balsara_switch = true;      // Balsara (1995)
  double xsph_epsilon = 0.0;       // Monaghan (1989) XSPH; 0 disables it
  double minimal_temperature = 0.0;
  double initial_temperature = 0.0;  // K; >0 overrides the ICs' internal energies
  double H_mass_fraction = 0.752;
  double H_ionization_temperature = 1e4;

  // The scheme with its own defaults of viscosity_alpha and viscosity_beta (classic: Monaghan's
  // fixed 1 and 2; sphenix: initial alpha 0.1, signal-velocity beta 3).
  void set_scheme(SphScheme s) {
    scheme = s;
    viscosity_alpha = s == SphScheme::sphenix ? 0.1 : 1.0;
    viscosity_beta = s == SphScheme::sphenix ? 3.0 : 2.0;
  }
};

enum class EquationOfStateChoice { ideal_gas, isothermal };

struct EquationOfStateParameters {
  EquationOfStateChoice type = EquationOfStateChoice::ideal_gas;
  double gamma = 5.0 / 3.0;
  double isothermal_internal_energy = 0.0;  // internal units; used by the isothermal option
};

}  // namespace kestrel
