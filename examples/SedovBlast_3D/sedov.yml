# 3D Sedov-Taylor blast (see README.md). Parameter names as in SWIFT.
MetaData:
  run_name: SedovBlast_3D

InternalUnitSystem:
  UnitMass_in_cgs:     1
  UnitLength_in_cgs:   1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs:  1
  UnitTemp_in_cgs:     1

Physics:
  hydro: sph

TimeIntegration:
  time_begin: 0.
  time_end:   0.05
  dt_min:     1e-9
  dt_max:     1e-2       # as in SWIFT's SedovBlast_3D example

Snapshots:
  basename:   sedov      # sedov_0000.hdf5 at t = 0, sedov_0001.hdf5 at t = 0.05
  time_first: 0.
  delta_time: 0.05

Statistics:
  delta_time: 1e-3       # statistics.txt: E_kin, E_int, E_tot for sedov_energy.png

SPH:
  resolution_eta: 1.2348
  CFL_condition:  0.1
  kernel:         cubic_spline

EoS:
  gamma: 1.6666666667

InitialConditions:
  file_name: ./sedov.hdf5
  periodic:  1
