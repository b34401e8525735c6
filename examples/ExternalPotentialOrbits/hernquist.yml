# Test-particle orbits in the Hernquist external potential (see README.md). Parameter names as
# in SWIFT. Self-gravity is off: 3 test particles (PartType1, mass 1e-6 each) orbit the
# potential's centre, (10, 10, 10) = the centre of the open box of side 20 (useabspos: 1).
MetaData:
  run_name: ExternalPotentialOrbits_hernquist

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
  external_potential: hernquist

TimeIntegration:
  time_begin: 0.
  time_end:   120   # 8.3 radial periods of the slowest orbit (T_r = 14.48)
  dt_min:     1e-8
  dt_max:     0.05

Snapshots:
  basename:   hernquist
  time_first: 0.
  delta_time: 0.6   # 200 intervals: hernquist_0000.hdf5 ... hernquist_0200.hdf5

Statistics:
  delta_time: 0.12
  energy_file_name:   statistics_hernquist   # .txt; the four runs share this folder
  timestep_file_name: timesteps_hernquist

InitialConditions:
  file_name: ./hernquist.hdf5
  periodic:  0

# Phi = -G M / (sqrt(r^2 + epsilon^2) + scalelength)
HernquistPotential:
  useabspos:     1
  position:      [10., 10., 10.]
  mass:          1.0
  scalelength:   1.0
  timestep_mult: 0.03
  epsilon:       0.01
