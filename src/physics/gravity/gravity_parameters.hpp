// Parameters of self-gravity (YAML section `Gravity`, SWIFT's key names).
#pragma once

#include <array>

namespace kestrel {

enum class MultipoleAcceptance { adaptive, geometric };

struct GravityParameters {
  double eta = 0.025;  // time-step criterion dt = sqrt(2 eta eps / |a|)
  MultipoleAcceptance MAC = MultipoleAcceptance::adaptive;
  double theta_cr = 0.7;
  double epsilon_fmm = 1e-3;
  int multipole_order = 4;
  bool direct = false;
  double comoving_DM_softening = 0.0;
  double max_physical_DM_softening = 0.0;
  double comoving_baryon_softening = 0.0;
  double max_physical_baryon_softening = 0.0;
  int mesh_side_length = 0;
  double a_smooth = 1.25;
  double r_cut_max = 4.5;
  double r_cut_min = 0.1;
  double rebuild_frequency = 0.01;
};

// The external potentials' sections (PointMassPotential, IsothermalPotential,
// HernquistPotential, NFWPotential); only the chosen one is read.
struct ExternalPotentialParameters {
  std::array<double, 3> position{0.0, 0.0, 0.0};
  bool useabspos = true;  // position is absolute; false: relative to the box centre
  double timestep_mult = 0.03;
  double epsilon = 0.0;   // softening of the isothermal, Hernquist and NFW potentials
  double mass = 0.0;      // point mass, Hernquist
  double vrot = 0.0;      // isothermal
  double scalelength = 0.0;  // Hernquist
  double M_200 = 0.0, concentration = 0.0, critical_density = 0.0;  // NFW
};

struct CosmologyParameters {
  double h = 0.6777;
  double a_begin = 0.0078125;
  double a_end = 1.0;
  double Omega_cdm = 0.0;
  double Omega_lambda = 0.0;
  double Omega_b = 0.0;
  double Omega_r = 0.0;
  double w_0 = -1.0;
  double w_a = 0.0;
  double T_nu_0 = 0.0;
  double N_ur = 0.0;
  int N_nu = 0;
};

}  // namespace kestrel
