# Test-particle orbits in the point-mass external potential (see README.md). Parameter names as
# in SWIFT. Self-gravity is off: 3 test particles (PartType1, mass 1e-6 each) orbit the
# potential's centre, (10, 10, 10) = the centre of the open box of side 20 (useabspos: 1).
MetaData:
  run_name: ExternalPotentialOrbits_point_mass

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
  external_potential: point_mass

TimeIntegration:
  time_begin: 0.
  time_end:   100   # 8.7 radial periods of the slowest orbit (T_r = 11.54)
  dt_min:     1e-8
  dt_max:     0.05

Snapshots:
  basename:   point_mass
  time_first: 0.
  delta_time: 0.5   # 200 intervals: point_mass_0000.hdf5 ... point_mass_0200.hdf5

Statistics:
  delta_time: 0.1
  energy_file_name:   statistics_point_mass   # .txt; the four runs share this folder
  timestep_file_name: timesteps_point_mass

InitialConditions:
  file_name: ./point_mass.hdf5
  periodic:  0

# Phi = -G M / r
PointMassPotential:
  useabspos:     1      # position is absolute (0: relative to the box centre)
  position:      [10., 10., 10.]
  mass:          1.0
  timestep_mult: 0.03   # dt = timestep_mult * sqrt(r / |a_ext|)
