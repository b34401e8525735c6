# Plummer sphere in equilibrium (see README.md): collisionless self-gravity only, G = M = a = 1.
# Parameter names as in SWIFT. The sphere sits at the centre (100, 100, 100) of an open box of
# side 200 (Header/BoxSize of the ICs).
MetaData:
  run_name: PlummerSphere_3D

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
  self_gravity: true
  external_potential: none

TimeIntegration:
  time_begin: 0.
  time_end:   21.08        # 10 t_dyn, t_dyn = sqrt(r_h^3 / (G M / 2)) = 2.108 (r_h = 1.305 a)
  dt_min:     1e-7
  dt_max:     0.1

Gravity:
  eta:                           0.025   # dt = sqrt(2 eta epsilon / |a|)
  MAC:                           adaptive
  theta_cr:                      0.7
  epsilon_fmm:                   0.001
  multipole_order:               4
  max_physical_DM_softening:     0.01    # Plummer-equivalent
  max_physical_baryon_softening: 0.01

Snapshots:
  basename:   plummer      # plummer_0000.hdf5 at t = 0 ... plummer_0020.hdf5 at t = 21.08
  time_first: 0.
  delta_time: 1.054        # t_dyn / 2

Statistics:
  delta_time: 0.1          # statistics.txt: E_kin, E_pot, E_tot against time

InitialConditions:
  file_name: ./plummer.hdf5
  periodic:  0
