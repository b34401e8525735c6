# Test-particle orbits in the isothermal-sphere external potential (see README.md). Parameter
# names as in SWIFT. Self-gravity is off: 3 test particles (PartType1, mass 1e-6 each) orbit the
# potential's centre, (10, 10, 10) = the centre of the open box of side 20 (useabspos: 1).
MetaData:
  run_name: ExternalPotentialOrbits_isothermal_sphere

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
  external_potential: isothermal_sphere

TimeIntegration:
  time_begin: 0.
  time_end:   60   # 8.9 radial periods of the slowest orbit (T_r = 6.728)
  dt_min:     1e-8
  dt_max:     0.05

Snapshots:
  basename:   isothermal_sphere
  time_first: 0.
  delta_time: 0.3   # 200 intervals: isothermal_sphere_0000.hdf5 ... isothermal_sphere_0200.hdf5

Statistics:
  delta_time: 0.06
  energy_file_name:   statistics_isothermal_sphere   # .txt; the four runs share this folder
  timestep_file_name: timesteps_isothermal_sphere

InitialConditions:
  file_name: ./isothermal_sphere.hdf5
  periodic:  0

# Phi = vrot^2 ln(sqrt(r^2 + epsilon^2)), a = -vrot^2 r_vec / (r^2 + epsilon^2)
IsothermalPotential:
  useabspos:     1
  position:      [10., 10., 10.]
  vrot:          1.0
  timestep_mult: 0.03
  epsilon:       0.01
