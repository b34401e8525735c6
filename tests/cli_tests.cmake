# End-to-end tests of the kestrel executable: options, a good run, and bad parameter files and
# initial conditions, each run by tests/cli/expect.py in a fresh temporary directory (exit status,
# messages on stdout/stderr, and for failures that nothing at all was written).
# The IC fixtures (good and bad HDF5 files) are written at test time by tests/cli/make_fixtures.py
# (ctest fixture cli_fixtures); the parameter files are in tests/cli/params/.
# Run them: cd build && ctest -R cli_ --output-on-failure   (label: cli)
# The regular expressions (python's re) are bracket arguments; they pass through the helpers'
# ARGN lists, so they write ';' as \x3b and literal '[' / ']' as \x5b / \x5d (CMake splits
# lists at ';' and does not split inside unbalanced brackets).

set(kestrel_cli_dir ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set(kestrel_cli_params ${kestrel_cli_dir}/params)
set(kestrel_cli_fixtures ${CMAKE_CURRENT_BINARY_DIR}/cli_fixtures)
set(kestrel_cli_exe $<TARGET_FILE:kestrel>)

add_test(NAME cli_make_fixtures
         COMMAND ${KESTREL_PYTHON} ${kestrel_cli_dir}/make_fixtures.py ${kestrel_cli_fixtures})
set_tests_properties(cli_make_fixtures PROPERTIES FIXTURES_SETUP cli_fixtures LABELS cli
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

# kestrel_cli_test(<case> <expect.py options>... -- <command>...): the test cli_<case>.
function(kestrel_cli_test name)
  add_test(NAME cli_${name} COMMAND ${KESTREL_PYTHON} ${kestrel_cli_dir}/expect.py ${ARGN})
  set_tests_properties(cli_${name} PROPERTIES FIXTURES_REQUIRED cli_fixtures TIMEOUT 60
                       LABELS cli ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endfunction()

# A run that must fail with an InputError (exit 1) before writing anything: `yml` is copied from
# tests/cli/params, `ic` from the fixtures; the remaining arguments are expect.py options, then
# `--` and kestrel's arguments after the executable.
function(kestrel_cli_input_error name yml ic)
  kestrel_cli_test(${name} --copy ${kestrel_cli_params}/${yml} --copy ${kestrel_cli_fixtures}/${ic}
                   --exit 1 --no-output --stderr [=[^kestrel: error: ]=] ${ARGN})
endfunction()

# ---- options -------------------------------------------------------------------------------
kestrel_cli_test(help --no-output
  --stdout [=[Usage: kestrel ]=] --stdout=--threads --stdout=-P,--param
  --stdout=--dry-run --stdout=--version
  -- ${kestrel_cli_exe} --help)
kestrel_cli_test(version --no-output
  --stdout [=[^Kestrel [0-9]+\.[0-9]+\.[0-9]+ \(git [0-9a-f]{7,}]=]
  --stdout [=[compiler: (GNU|Clang|Intel|AppleClang|IntelLLVM) [0-9.]+]=]
  --stdout [=[physics: hydro: sph \| none]=] --stdout [=[kernels: cubic_spline]=]
  -- ${kestrel_cli_exe} --version)
kestrel_cli_test(no_arguments --exit 1 --no-output
  --stderr [=[^kestrel: error: command line: no parameter file given \(usage: kestrel ]=]
  -- ${kestrel_cli_exe})
kestrel_cli_test(unknown_option --exit 1 --no-output
  --stderr [=[^kestrel: error: command line: .*--bogus.*kestrel --help]=]
  -- ${kestrel_cli_exe} --bogus good.yml)
kestrel_cli_test(bad_thread_count --exit 1 --no-output
  --stderr [=[^kestrel: error: command line: .*--threads]=]
  -- ${kestrel_cli_exe} --threads 0 good.yml)

# ---- good runs -----------------------------------------------------------------------------
kestrel_cli_test(dry_run --copy ${kestrel_cli_params}/good.yml
  --copy ${kestrel_cli_fixtures}/good.hdf5 --no-output
  --stdout [=[^Dry run: the parameter file good\.yml and the initial conditions \./good\.hdf5 are valid\. Nothing was written\.]=]
  --stdout [=[particles: gas 512]=]
  -- ${kestrel_cli_exe} --threads 2 --dry-run good.yml)
# The snapshot folder is created by a run, not by a dry run.
kestrel_cli_test(dry_run_subdir --copy ${kestrel_cli_params}/good_sph.yml
  --copy ${kestrel_cli_fixtures}/good_sph.hdf5 --no-output
  --stdout [=[^Dry run: .* are valid\.]=]
  -- ${kestrel_cli_exe} --threads 2 --dry-run -P Snapshots:subdir:snapshots good_sph.yml)

# Free-streaming particles (hydro: none): 8 steps, snapshots at t = 0, 0.5, 1; a -P override.
kestrel_cli_test(run_free_streaming --copy ${kestrel_cli_params}/good.yml
  --copy ${kestrel_cli_fixtures}/good.hdf5
  --stdout [=[^Run finished: 8 steps, 4096 particle updates \(100.0 % of particles x steps\), 3 snapshots]=]
  --file used_parameters.yml [=[^  hydro: none$]=]
  --file used_parameters.yml [=[^  self_gravity: false  # default$]=]
  --file used_parameters.yml [=[^  dt_max: 0\.125$]=]
  --file used_parameters.yml [=[^  basename: freebox$]=]
  --file timesteps.txt [=[\A#\s+step\s+time\s+dt\s+min_bin\s+max_bin\s+updates\s+wall_ms]=]
  --file timesteps.txt [=[^\s+8\s+1\.0+e\+00\s+1\.25000e-01\s]=]
  --file statistics.txt [=[^# \(1\) Step \x5b-\x5d$]=]
  --file statistics.txt [=[^# \(2\) Time \x5bU_t\x5d$]=]
  --file statistics.txt [=[^# \(3\) M_gas \x5bU_M\x5d$]=]
  --file statistics.txt [=[^# \(6\) E_kin \x5bU_M U_L\^2 U_t\^-2\x5d$]=]
  --file statistics.txt [=[^# \(10\) p_x \x5bU_M U_L U_t\^-1\x5d$]=]
  --file statistics.txt [=[^#\s+Step\s+Time\s+M_gas]=]
  --exists freebox_0000.hdf5 --exists freebox_0001.hdf5 --exists freebox_0002.hdf5
  --absent freebox_0003.hdf5 --absent *.tmp --absent box_*.hdf5 --absent task_times.txt
  -- ${kestrel_cli_exe} --threads 2 -P Snapshots:basename:freebox good.yml)

# SPH on 1000 particles, 16 steps; -P overrides of a number and of a default.
kestrel_cli_test(run_sph --copy ${kestrel_cli_params}/good_sph.yml
  --copy ${kestrel_cli_fixtures}/good_sph.hdf5
  --stdout [=[^Run finished: 16 steps, 16000 particle updates \(100.0 % of particles x steps\), 2 snapshots]=]
  --stdout [=[^  physics: hydro sph \(SPHENIX, Cubic spline \(M4\)\), self-gravity off]=]
  --file used_parameters.yml [=[^  hydro: sph$]=]
  --file used_parameters.yml [=[^  scheme: sphenix  # default$]=]
  --file used_parameters.yml [=[^  viscosity_length: 0\.05  # default$]=]
  --file used_parameters.yml [=[^  resolution_eta: 1\.3$]=]
  --file used_parameters.yml [=[^  viscosity_alpha: 0\.8$]=]
  --file used_parameters.yml [=[^  h_tolerance: 1e-04  # default$]=]
  --file timesteps.txt [=[\A#\s+step\s+time\s+dt]=]
  --file statistics.txt [=[^# \(9\) E_tot \x5bU_M U_L\^2 U_t\^-2\x5d$]=]
  --exists sph_0000.hdf5 --exists sph_0001.hdf5 --absent *.tmp --absent *.partial
  --stdout [=[^Steps' thread time: .*compute_force \d+\.\d %.* \(task_times\.txt\)\.$]=]
  --file task_times.txt [=[^#\s+kind\s+tasks\s+seconds\s+share$]=]
  --python-check ${kestrel_cli_dir}/check_task_times.py
  -- ${kestrel_cli_exe} --threads 2 -P SPH:resolution_eta:1.3 -P SPH:viscosity_alpha:0.8
     good_sph.yml)

# A particle's time step below TimeIntegration:dt_min stops the run (exit 2), naming it.
kestrel_cli_test(run_sph_dt_min --copy ${kestrel_cli_params}/good_sph.yml
  --copy ${kestrel_cli_fixtures}/good_sph.hdf5 --exit 2
  --stderr [=[^kestrel: physics error: step \d+: particle ID \d+ \(index \d+\) at \(.*\): its time step .* is below TimeIntegration:dt_min = 5]=]
  -- ${kestrel_cli_exe} --threads 2 -P TimeIntegration:dt_min:5 -P TimeIntegration:dt_max:10
     good_sph.yml)

# Positions outside a periodic box are wrapped into it (and rejected in an open box, below).
kestrel_cli_test(ic_outside_periodic_box_wrapped --copy ${kestrel_cli_params}/good.yml
  --copy ${kestrel_cli_fixtures}/wrapped.hdf5
  --stdout [=[^Run finished: 8 steps]=] --exists box_0000.hdf5
  --python-check ${kestrel_cli_dir}/check_wrapped.py
  -- ${kestrel_cli_exe} --threads 2 -P InitialConditions:file_name:wrapped.hdf5 good.yml)

# The foundation's default scene, examples/UniformBox_3D, end to end with 8^3 particles.
kestrel_cli_test(uniformbox_scene
  --stdout [=["max_position_error": [0-9.e+-]+, "max_velocity_change": 0\.0, "n_particles": 512, "n_wrapped": [1-9]]=]
  --stdout [=["passed": true]=]
  --exists uniformBox.png --exists uniformBox_norms.json --exists uniformBox_0004.hdf5
  -- bash ${kestrel_cli_dir}/uniformbox_scene.sh ${kestrel_cli_exe} ${KESTREL_PYTHON})

# ---- parameter errors: the message names the file and Section:key --------------------------
kestrel_cli_input_error(param_unknown_key unknown_key.yml good_sph.hdf5
  --stderr [=[^kestrel: error: unknown_key\.yml: SPH:resolution_etaa: unknown key\x3b did you mean 'SPH:resolution_eta'\?]=]
  -- ${kestrel_cli_exe} unknown_key.yml)
kestrel_cli_input_error(param_unknown_section unknown_section.yml good.hdf5
  --stderr [=[^kestrel: error: unknown_section\.yml: Statistic: unknown section\x3b did you mean 'Statistics'\?]=]
  -- ${kestrel_cli_exe} unknown_section.yml)
kestrel_cli_input_error(param_string_for_number string_for_number.yml good.hdf5
  --stderr [=[^kestrel: error: string_for_number\.yml: TimeIntegration:dt_max: expected a (finite )?real number, got 'fast' \(line 20\)]=]
  -- ${kestrel_cli_exe} string_for_number.yml)
kestrel_cli_input_error(param_list_for_scalar list_for_scalar.yml good.hdf5
  --stderr [=[^kestrel: error: list_for_scalar\.yml: TimeIntegration:time_end: expected a real number, got a list of 2 entries \(line 18\)]=]
  -- ${kestrel_cli_exe} list_for_scalar.yml)
kestrel_cli_input_error(param_out_of_range out_of_range.yml good_sph.hdf5
  --stderr [=[^kestrel: error: out_of_range\.yml: SPH:CFL_condition: value 1\.5 is out of range: must be in \(0, 1\x5d]=]
  -- ${kestrel_cli_exe} out_of_range.yml)
kestrel_cli_input_error(param_missing_required missing_required.yml good.hdf5
  --stderr [=[^kestrel: error: missing_required\.yml: TimeIntegration:time_end: missing required key]=]
  -- ${kestrel_cli_exe} missing_required.yml)
# SHOULD: point at the misspelt key (time_endd), e.g. "TimeIntegration:time_endd: unknown key;
# did you mean 'TimeIntegration:time_end'?", not only report time_end as missing.
kestrel_cli_input_error(param_misspelt_required_key misspelt_required.yml good.hdf5
  --stderr [=[^kestrel: error: misspelt_required\.yml: TimeIntegration:time_end]=]
  --stderr [=[time_endd]=]
  -- ${kestrel_cli_exe} misspelt_required.yml)
# SHOULD: reject a required key without a value ("time_end:"); it must not take a default.
kestrel_cli_input_error(param_required_key_empty empty_required.yml good.hdf5
  --stderr [=[^kestrel: error: empty_required\.yml: TimeIntegration:time_end: ]=]
  -- ${kestrel_cli_exe} empty_required.yml)
kestrel_cli_input_error(param_bad_choice bad_choice.yml good_sph.hdf5
  --stderr [=[^kestrel: error: bad_choice\.yml: SPH:kernel: 'cubic_splin' is not one of cubic_spline \| .*\x3b did you mean 'cubic_spline'\?]=]
  -- ${kestrel_cli_exe} bad_choice.yml)
kestrel_cli_input_error(param_not_yaml not_yaml.yml good.hdf5
  --stderr [=[^kestrel: error: not_yaml\.yml: not valid YAML: .*\(line 23, column [0-9]+\)]=]
  -- ${kestrel_cli_exe} not_yaml.yml)
kestrel_cli_input_error(param_not_a_mapping not_parameters.yml good.hdf5
  --stderr [=[^kestrel: error: not_parameters\.yml: not a Kestrel parameter file]=]
  -- ${kestrel_cli_exe} not_parameters.yml)
kestrel_cli_input_error(param_missing_file good.yml good.hdf5
  --stderr [=[^kestrel: error: nothere\.yml: parameter file not found]=]
  -- ${kestrel_cli_exe} nothere.yml)

# ---- -P overrides --------------------------------------------------------------------------
kestrel_cli_input_error(override_bad_syntax good.yml good.hdf5
  --stderr [=[^kestrel: error: -P SPH:resolution_eta: expected the form Section:key:value]=]
  -- ${kestrel_cli_exe} -P SPH:resolution_eta good.yml)
kestrel_cli_input_error(override_bad_yaml good.yml good.hdf5
  --stderr [=[^kestrel: error: -P SPH:resolution_eta:\{1: value is not valid YAML]=]
  -- ${kestrel_cli_exe} -P SPH:resolution_eta:{1 good.yml)
kestrel_cli_input_error(override_unknown_key good.yml good.hdf5
  --stderr [=[^kestrel: error: good\.yml: SPH:resolution_etaa \(set with -P on the command line\): unknown key\x3b did you mean 'SPH:resolution_eta'\?]=]
  -- ${kestrel_cli_exe} -P SPH:resolution_etaa:1.3 good.yml)
kestrel_cli_input_error(override_out_of_range good_sph.yml good_sph.hdf5
  --stderr [=[^kestrel: error: good_sph\.yml: SPH:CFL_condition \(set with -P on the command line\): value 2 is out of range]=]
  -- ${kestrel_cli_exe} -P SPH:CFL_condition:2 good_sph.yml)
# SHOULD: say that the unknown section came from -P and name the key given there (Foo:bar).
kestrel_cli_input_error(override_unknown_section good.yml good.hdf5
  --stderr [=[^kestrel: error: .*Foo.*unknown section]=]
  --stderr=-P --stderr [=[Foo:bar]=]
  -- ${kestrel_cli_exe} -P Foo:bar:1 good.yml)
# SHOULD: not cite "(line 1)" after the parameter file's name: the value came from -P.
kestrel_cli_input_error(override_wrong_type good.yml good.hdf5
  --stderr [=[^kestrel: error: good\.yml: TimeIntegration:dt_max \(set with -P on the command line\): expected a (finite )?real number, got 'abc']=]
  --not-stderr [=[\(line [0-9]+\)]=]
  -- ${kestrel_cli_exe} -P TimeIntegration:dt_max:abc good.yml)

# ---- initial-condition errors: the message names the IC file, the dataset, and for particle
# problems the index and the ID (IDs are index + 1001 in the fixtures) ------------------------
function(kestrel_cli_ic_error name ic)
  kestrel_cli_input_error(${name} good.yml ${ic} ${ARGN}
    -- ${kestrel_cli_exe} -P InitialConditions:file_name:${ic} good.yml)
endfunction()
kestrel_cli_input_error(ic_missing_file good.yml good.hdf5
  --stderr [=[^kestrel: error: nothere\.hdf5: initial conditions file not found \(InitialConditions:file_name\)]=]
  -- ${kestrel_cli_exe} -P InitialConditions:file_name:nothere.hdf5 good.yml)
kestrel_cli_ic_error(ic_not_hdf5 not_hdf5.hdf5
  --stderr [=[^kestrel: error: not_hdf5\.hdf5: not an HDF5 file]=])
kestrel_cli_ic_error(ic_missing_masses no_masses.hdf5
  --stderr [=[^kestrel: error: no_masses\.hdf5: missing dataset PartType0/Masses \(and Header:MassTable\x5b0\x5d is 0\)]=])
kestrel_cli_ic_error(ic_count_mismatch count_mismatch.hdf5
  --stderr [=[^kestrel: error: count_mismatch\.hdf5: PartType0/Velocities has 511 entries but Header:NumPart_ThisFile gives 512]=])
kestrel_cli_ic_error(ic_nan_coordinates nan_coordinates.hdf5
  --stderr [=[^kestrel: error: nan_coordinates\.hdf5: PartType0/Coordinates: non-finite value nan in component x at particle index 17 \(ID 1018\)]=])
kestrel_cli_ic_error(ic_inf_velocities inf_velocities.hdf5
  --stderr [=[^kestrel: error: inf_velocities\.hdf5: PartType0/Velocities: non-finite value inf in component y at particle index 42 \(ID 1043\)]=])
kestrel_cli_ic_error(ic_zero_mass zero_mass.hdf5
  --stderr [=[^kestrel: error: zero_mass\.hdf5: PartType0/Masses: mass must be positive, found 0 at particle index 7 \(ID 1008\)]=])
kestrel_cli_ic_error(ic_negative_smoothing_length negative_h.hdf5
  --stderr [=[^kestrel: error: negative_h\.hdf5: PartType0/SmoothingLength: smoothing length must be positive, found -0\.1[0-9]* at particle index 99 \(ID 1100\)]=])
kestrel_cli_ic_error(ic_negative_internal_energy negative_u.hdf5
  --stderr [=[^kestrel: error: negative_u\.hdf5: PartType0/InternalEnergy: internal energy must not be negative, found -1 at particle index 250 \(ID 1251\)]=])
kestrel_cli_input_error(ic_outside_open_box good.yml wrapped.hdf5
  --stderr [=[^kestrel: error: wrapped\.hdf5: PartType0/Coordinates: particle index 3 \(ID 1004\) at x = 1\.25 lies outside the open box \x5b0, 1\)]=]
  -- ${kestrel_cli_exe} -P InitialConditions:file_name:wrapped.hdf5
     -P InitialConditions:periodic:0 good.yml)

# ---- gravity --------------------------------------------------------------------------------
# Self-gravity without hydro (512 particles, open box), FMM and direct summation.
kestrel_cli_test(run_gravity --copy ${kestrel_cli_params}/good_gravity.yml
  --copy ${kestrel_cli_fixtures}/good.hdf5
  --stdout [=[^  physics: hydro none, self-gravity on, external potential none]=]
  --stdout [=[^  initial gravity \(self-gravity FMM \(order 4, adaptive MAC epsilon_fmm 0\.001\)\)]=]
  --stdout [=[^Run finished: \d+ steps, \d+ particle updates .* 2 snapshots, \d+ gravity tree rebuilds]=]
  --file used_parameters.yml [=[^  self_gravity: true$]=]
  --file used_parameters.yml [=[^  multipole_order: 4  # default$]=]
  --file used_parameters.yml [=[^  gravity_leaf_size: 32  # default$]=]
  --file statistics.txt [=[^#\s+Step\s+Time\s+M_gas]=]
  --file task_times.txt [=[^\s+gravity_long_range\s+[1-9]\d*\s+\d+\.\d+\s+\d\.\d+$]=]
  --not-file task_times.txt [=[^\s+(compute_force|rebuilds)\s]=]
  --exists gravity_0000.hdf5 --exists gravity_0001.hdf5
  -- ${kestrel_cli_exe} --threads 2 good_gravity.yml)
kestrel_cli_test(run_gravity_direct --copy ${kestrel_cli_params}/good_gravity.yml
  --copy ${kestrel_cli_fixtures}/good.hdf5
  --stdout [=[^  initial gravity \(self-gravity by direct summation\)]=]
  -- ${kestrel_cli_exe} --threads 2 -P Gravity:direct:1 good_gravity.yml)
kestrel_cli_test(run_external_point_mass --copy ${kestrel_cli_params}/good_gravity.yml
  --copy ${kestrel_cli_fixtures}/good.hdf5
  --stdout [=[^  initial gravity \(external potential\)]=]
  -- ${kestrel_cli_exe} --threads 2 -P Physics:self_gravity:0
     -P Physics:external_potential:point_mass -P PointMassPotential:position:[0.5,0.5,-1]
     -P PointMassPotential:mass:1 good_gravity.yml)
kestrel_cli_input_error(gravity_periodic good_gravity.yml good.hdf5
  --stderr [=[good_gravity\.yml: gravity needs an open box \(InitialConditions:periodic: 0\)]=]
  -- ${kestrel_cli_exe} -P InitialConditions:periodic:1 good_gravity.yml)
kestrel_cli_input_error(gravity_zero_softening good_gravity.yml good.hdf5
  --stderr [=[Gravity:max_physical_baryon_softening must be > 0 for gas]=]
  -- ${kestrel_cli_exe} -P Gravity:max_physical_baryon_softening:0 good_gravity.yml)
kestrel_cli_input_error(point_mass_without_section good_gravity.yml good.hdf5
  --stderr [=[PointMassPotential:position]=]
  -- ${kestrel_cli_exe} -P Physics:external_potential:point_mass good_gravity.yml)
# SPH with self-gravity: the gravity solver's accelerations reach the gas, whose snapshot
# carries Potentials and Accelerations besides the hydrodynamic ones.
kestrel_cli_test(run_sph_gravity --copy ${kestrel_cli_params}/good_sph.yml
  --copy ${kestrel_cli_fixtures}/good_sph.hdf5
  --stdout [=[^  physics: hydro sph \(SPHENIX, Cubic spline \(M4\)\), self-gravity on]=]
  --stdout [=[^Run finished: 16 steps, 16000 particle updates .* 2 snapshots, \d+ tree rebuilds, \d+ gravity tree rebuilds]=]
  --file task_times.txt [=[^\s+gravity_\w+\s+[1-9]\d*\s]=]
  --file task_times.txt [=[^\s+compute_force\s+[1-9]\d*\s]=]
  --exists sph_0001.hdf5
  -- ${kestrel_cli_exe} --threads 2 -P Physics:self_gravity:1 -P InitialConditions:periodic:0
     -P PhysicalConstants:G:1 -P Gravity:eta:0.025 -P Gravity:max_physical_baryon_softening:0.05
     -P Gravity:max_physical_DM_softening:0.05 good_sph.yml)
