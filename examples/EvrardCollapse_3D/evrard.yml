# Evrard (1988) adiabatic collapse (see README.md): SPH + self-gravity, G = M = R = 1.
# Parameter names as in SWIFT. The sphere sits at the centre (5, 5, 5) of an open box of side
# 10 (Header/BoxSize of the ICs).
MetaData:
  run_name: EvrardCollapse_3D

InternalUnitSystem:        # cgs = 1; G is set to 1 below
  UnitMass_in_cgs:     1
  UnitLength_in_cgs:   1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs:  1
  UnitTemp_in_cgs:     1

PhysicalConstants:
  G: 1.0

Physics:
  hydro: sph
  self_gravity: true
  external_potential: none

TimeIntegration:
  time_begin: 0.
  time_end:   3.
  dt_min:     1e-8
  dt_max:     1e-2

Gravity:
  eta:                           0.025
  MAC:                           adaptive
  theta_cr:                      0.7
  epsilon_fmm:                   0.001
  multipole_order:               4
  max_physical_DM_softening:     0.01    # Plummer-equivalent (no dark matter here)
  max_physical_baryon_softening: 0.01

Snapshots:
  basename:   evrard       # evrard_0000.hdf5 at t = 0 ... evrard_0030.hdf5 at t = 3
  time_first: 0.
  delta_time: 0.1          # evrard_0008.hdf5 at t = 0.8 for the profiles

Statistics:
  delta_time: 0.01         # statistics.txt: E_kin, E_int, E_pot, E_tot for evrard_energy.png

SPH:
  resolution_eta: 1.2348
  CFL_condition:  0.1
  kernel:         cubic_spline

EoS:
  gamma: 1.6666666667

InitialConditions:
  file_name: ./evrard.hdf5
  periodic:  0
