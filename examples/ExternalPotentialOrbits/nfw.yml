# Test-particle orbits in the NFW external potential (see README.md). Parameter names as
# in SWIFT. Self-gravity is off: 3 test particles (PartType1, mass 1e-6 each) orbit the
# potential's centre, (10, 10, 10) = the centre of the open box of side 20 (useabspos: 1).
MetaData:
  run_name: ExternalPotentialOrbits_nfw

InternalUnitSystem:        # cgs = 1; G is set to 1 below
  UnitMass_in_cgs:     1
  UnitLength_in_cgs:   1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs:  1
  UnitTemp_in_cgs:     1

PhysicalConstants:
  G: 1.0

Physics:
  hydro: none
  self_gravity: false
  external_potential: nfw

TimeIntegration:
  time_begin: 0.
  time_end:   12   # 7.8 radial periods of the slowest orbit (T_r = 1.536)
  dt_min:     1e-8
  dt_max:     0.005

Snapshots:
  basename:   nfw
  time_first: 0.
  delta_time: 0.06   # 200 intervals: nfw_0000.hdf5 ... nfw_0200.hdf5

Statistics:
  delta_time: 0.012
  energy_file_name:   statistics_nfw   # .txt; the four runs share this folder
  timestep_file_name: timesteps_nfw

InitialConditions:
  file_name: ./nfw.hdf5
  periodic:  0

# Phi = -G M_200 / f(c) ln(1 + r_e / r_s) / r_e, r_e = sqrt(r^2 + epsilon^2),
# f(c) = ln(1 + c) - c / (1 + c), r_s = R_200 / concentration,
# R_200 = (3 M_200 / (4 pi 200 critical_density))^(1/3) = 1.0608, r_s = 0.10608
NFWPotential:
  useabspos:        1
  position:         [10., 10., 10.]
  M_200:            1.0
  concentration:    10.0
  critical_density: 1.0e-3
  timestep_mult:    0.03
  epsilon:          0.01
