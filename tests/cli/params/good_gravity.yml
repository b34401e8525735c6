# Self-gravity without hydro: the 512 particles of good.hdf5 (gas, moving under gravity alone)
# in an open unit box, G = 1, to t = 0.1.
MetaData:
  run_name: cli_gravity

InternalUnitSystem:
  UnitMass_in_cgs:     1
  UnitLength_in_cgs:   1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs:  1
  UnitTemp_in_cgs:     1

PhysicalConstants:
  G: 1.0

Physics:
  hydro: none
  self_gravity: true

Gravity:
  eta: 0.025
  max_physical_DM_softening: 0.05
  max_physical_baryon_softening: 0.05

TimeIntegration:
  time_begin: 0.
  time_end:   0.1
  dt_min:     1e-8
  dt_max:     0.01

Snapshots:
  basename:   gravity
  time_first: 0.
  delta_time: 0.1

Statistics:
  delta_time: 0.05

InitialConditions:
  file_name: ./good.hdf5
  periodic:  0
