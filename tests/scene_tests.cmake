# Scene regression tests: small versions of the example scenes (examples/<Scene>/), run end to end
# by tests/scenes/run_scene.py: makeIC.py at a small size, kestrel with -P overrides, the scene's
# analyse.py --no-plot, then each norm of its JSON line checked against a bound.
# Run them: cd build && ctest -R scene_ --output-on-failure   (label: scene)
#
# Bounds: measured value x 1.25 (2 significant figures) for upper bounds, measured / 1.25 for
# lower ones (--min), |measured| x 1.25 for signed quantities (--abs-max). Kestrel is
# deterministic for a given build, so the margin only absorbs compiler/platform differences; a
# real loss of accuracy fails. The measured values, and the full-size accuracy runs they come
# from, are in docs/accuracy.md ("Bounds used by the tests"): update both together.
#
# scene_determinism runs Sod 3D with --threads 1 and --threads 2 and requires bitwise identical
# snapshots, timesteps.txt (less its wall_ms column), statistics.txt and used_parameters.yml
# (tests/scenes/determinism.py); scene_determinism_evrard does the same for SPH with
# self-gravity, whose tasks share one graph.

set(kestrel_scene_driver ${CMAKE_CURRENT_SOURCE_DIR}/scenes/run_scene.py)
set(kestrel_scene_work ${CMAKE_CURRENT_BINARY_DIR}/scene_runs)

# kestrel_scene_test(<name> <Scene> <run_scene.py options>...): the test scene_<name>, run in
# build/tests/scene_runs/<name>.
function(kestrel_scene_test name scene)
  add_test(NAME scene_${name}
           COMMAND ${KESTREL_PYTHON} ${kestrel_scene_driver}
                   --kestrel $<TARGET_FILE:kestrel> --source-dir ${PROJECT_SOURCE_DIR}
                   --work-dir ${kestrel_scene_work}/${name} --scene ${scene} ${ARGN})
  set_tests_properties(scene_${name} PROPERTIES TIMEOUT 120 LABELS scene
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
endfunction()

# ---- Sod shock tubes (t = 0.2, L1 over |x - 1| < 0.5) ---------------------------------------
# 1D, the scene's default 800 particles per unit length (900 particles).
kestrel_scene_test(sod_1d SodShock_1D --threads 1
  --max L1_rho=0.0032 --max L1_v=0.0055 --max L1_P=0.0041 --max L1_u=0.0076)
# 2D, --nx 48 (1296 particles).
kestrel_scene_test(sod_2d SodShock_2D "--ic=--nx 48" --threads 1
  --max L1_rho=0.025 --max L1_v=0.044 --max L1_P=0.027 --max L1_u=0.045)
# 3D, --nx 24 cubic lattice (3888 particles).
kestrel_scene_test(sod_3d SodShock_3D "--ic=--nx 24" --threads 1
  --max L1_rho=0.035 --max L1_v=0.058 --max L1_P=0.050 --max L1_u=0.081)
# 3D, --nx 24 perturbed lattice (3888 particles, seed 1234).
kestrel_scene_test(sod_3d_perturbed SodShock_3D "--ic=--nx 24 --lattice perturbed" --threads 1
  --max L1_rho=0.044 --max L1_v=0.097 --max L1_P=0.058 --max L1_u=0.086)

# ---- Sedov blast 3D: --n 24 (13824 particles), t = 0.05 --------------------------------------
# Individual time steps with the limiter, the neighbour-consistent kick and the SPHENIX scheme
# (the defaults). Energy -3.2e-4 (-2.5e-4 without the consistent kick, +4.1e-4 also with
# TimeIntegration:time_step_limiter_wake_up_ratio: 4, SWIFT's wake-up).
kestrel_scene_test(sedov_3d SedovBlast_3D "--ic=--n 24" --threads 1
  --max L1_rho=0.36 --max L1_v=0.41 --max L1_P=0.83 --min peak_density=1.4
  --abs-max shock_radius_error=0.036 --abs-max energy_change=4.0e-4)
# The same with one global step: the same accuracy, for several times the particle updates.
kestrel_scene_test(sedov_3d_global_step SedovBlast_3D "--ic=--n 24" --threads 1
  -P TimeIntegration:global_time_step:1
  --max L1_rho=0.36 --max L1_v=0.41 --max L1_P=0.83 --min peak_density=1.4
  --abs-max shock_radius_error=0.036 --abs-max energy_change=5.5e-4)
# The classic scheme (Monaghan 1992 viscosity, no conduction): the shock lags (-8.6 %), which
# the SPHENIX bound above (3.6 %) would not allow.
kestrel_scene_test(sedov_3d_classic SedovBlast_3D "--ic=--n 24" --threads 1
  -P SPH:scheme:classic
  --max L1_rho=0.39 --max L1_v=0.46 --max L1_P=1.0 --min peak_density=1.7
  --abs-max shock_radius_error=0.11 --abs-max energy_change=9.0e-4)
# Without the limiter the shock runs into sleeping particles: total energy is not conserved
# (+4.0 % measured, against -3.2e-4 with it). The bound is a lower one: the test shows that the
# limiter matters.
kestrel_scene_test(sedov_3d_no_limiter SedovBlast_3D "--ic=--n 24" --threads 1
  -P TimeIntegration:time_step_limiter:0 --min energy_change=0.032)
# The same without the neighbour-consistent kick: +32 %. The sleeping particles' own pair terms
# are what the limiter's absence breaks most; the test shows that the consistent kick matters.
kestrel_scene_test(sedov_3d_no_limiter_plain_kick SedovBlast_3D "--ic=--n 24" --threads 1
  -P TimeIntegration:time_step_limiter:0 -P TimeIntegration:neighbour_consistent_kick:0
  --min energy_change=0.26)

# ---- Gresho vortex 2D: --n 48 (2304 particles), to t = 0.5 -----------------------------------
kestrel_scene_test(gresho_2d GreshoVortex_2D "--ic=--n 48" --threads 1
  -P TimeIntegration:time_end:0.5 -P Snapshots:delta_time:0.5
  --max L1_vphi=0.17 --max L1_vr=0.11 --max L1_P=0.14 --min v_phi_peak=0.56)

# ---- Noh 2D: --n 64 (3228 particles), t = 0.25 -----------------------------------------------
kestrel_scene_test(noh_2d Noh_2D "--ic=--n 64" --threads 1
  --max L1_rho=4.3 --max L1_v=0.27 --max L1_P=1.3 --max wall_heating_deficit=0.73
  --abs-max post_shock_density_error=0.32 --abs-max shock_radius_error=0.21)

# ---- gravity (measured 2026-12-13; docs/accuracy.md "Gravity") ------------------------------
# The three sphere runs take 15-60 s each in the Release build; the sanitizer build (several
# times slower) leaves them out: it runs the gravity code in test_gravity, the CLI runs and the
# orbit scenes below.
if(NOT KESTREL_SANITIZE)
# Plummer sphere, 2000 particles, eps = 0.05 (0.01 is too small at this N), 10 t_dyn.
kestrel_scene_test(plummer_3d PlummerSphere_3D "--ic=--n 2000" --threads 1
  -P Gravity:max_physical_DM_softening:0.05
  --abs-max energy_change=8.0e-4 --max energy_max_change=1.2e-3
  --max lagrangian_max_drift=0.12 --min virial_ratio_final=0.80 --max virial_ratio_final=1.25)
# Hernquist sphere, 2000 particles, eps = 0.05, 5 t_dyn (the Lagrangian drift is the 10 %
# radius's, from two-body relaxation of the cusp at this N).
kestrel_scene_test(hernquist_3d HernquistSphere_3D "--ic=--n 2000" --threads 1
  -P Gravity:max_physical_DM_softening:0.05 -P TimeIntegration:time_end:26.525
  -P Snapshots:delta_time:2.6525
  --abs-max energy_change=2.5e-4 --max energy_max_change=2.5e-4
  --max lagrangian_max_drift=0.22 --min virial_ratio_final=0.80 --max virial_ratio_final=1.25)
# Evrard collapse, --n 16 (2176 particles), t = 0 to 3: SPH and self-gravity in one run.
kestrel_scene_test(evrard_3d EvrardCollapse_3D "--ic=--n 16" --threads 2
  --abs-max energy_change=2.6e-4 --max energy_max_change=1.0e-3 --min E_int_max=0.97
  --min time_max_E_int=0.98 --max time_max_E_int=1.54 --max L1_log_rho=0.20)
set_tests_properties(scene_evrard_3d PROPERTIES PROCESSORS 2)
endif()
# Test-particle orbits in each external potential (3 orbits, 201 snapshots each): energy,
# angular momentum (at the outputs, between synchronisation points), radial period and
# apsidal precession against the analytic integrals, and the snapshot fields against the
# potential's formula.
foreach(potential_bounds
    "point_mass 1.7e-3 3.3e-4 1.4e-4 5.4e-4"
    "isothermal_sphere 3.7e-4 1.1e-4 1.4e-4 3.2e-4"
    "hernquist 2.4e-4 2.5e-5 1.2e-4 9.7e-5"
    "nfw 1.8e-4 1.2e-5 1.3e-4 1.1e-4")
  separate_arguments(b UNIX_COMMAND "${potential_bounds}")
  list(GET b 0 potential)
  list(GET b 1 energy)
  list(GET b 2 period)
  list(GET b 3 angular_momentum)
  list(GET b 4 precession)
  kestrel_scene_test(orbit_${potential} ExternalPotentialOrbits:${potential}
    "--ic=--potential ${potential}" --threads 1
    --max energy_max_change=${energy} --max period_max_error=${period}
    --max angular_momentum_max_change=${angular_momentum}
    --max precession_max_error=${precession}
    --max potential_formula_error=1e-12 --max acceleration_formula_error=1e-12)
endforeach()

# ---- determinism: Sod 3D --nx 24, --threads 1 against --threads 2 ----------------------------
add_test(NAME scene_determinism
         COMMAND ${KESTREL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scenes/determinism.py
                 --kestrel $<TARGET_FILE:kestrel> --source-dir ${PROJECT_SOURCE_DIR}
                 --work-dir ${kestrel_scene_work}/determinism --scene SodShock_3D
                 "--ic=--nx 24" --threads 1 --threads 2)
set_tests_properties(scene_determinism PROPERTIES TIMEOUT 120 LABELS scene PROCESSORS 2
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

# ---- determinism with SPH and self-gravity in one graph: Evrard --n 16 to t = 0.5 -----------
# (9 s for both runs in the Release build; the sanitizer suite leaves it out, `long`.)
add_test(NAME scene_determinism_evrard
         COMMAND ${KESTREL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scenes/determinism.py
                 --kestrel $<TARGET_FILE:kestrel> --source-dir ${PROJECT_SOURCE_DIR}
                 --work-dir ${kestrel_scene_work}/determinism_evrard --scene EvrardCollapse_3D
                 "--ic=--n 16" --threads 1 --threads 2 -P TimeIntegration:time_end:0.5)
set_tests_properties(scene_determinism_evrard PROPERTIES TIMEOUT 120 LABELS "scene;long"
                     PROCESSORS 2 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

# Scene tests whose code paths other scenes run too (the global step's branch, the 2D solver),
# labelled `long`: the sanitizer suite (`ctest -LE long`, several times slower) leaves them out.
# Sanitizer times measured 2026-12-13: 54 s, 20 s, 19 s.
set_property(TEST scene_sedov_3d_global_step scene_noh_2d scene_gresho_2d
             APPEND PROPERTY LABELS long)
