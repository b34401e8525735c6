# Tests of the tools: kestrel-make-glass (tools/glass), the glass option of the Sod 3D makeIC.py,
# tools/plot_task_dump.py on a task dump of a small Sod run, and a smoke run of tools/bench.
# Run them: cd build && ctest -L tools --output-on-failure
# Everything is written under <build>/tests/tools/.

set(kestrel_tools_dir ${CMAKE_CURRENT_BINARY_DIR}/tools)
set(kestrel_sod3d_dir ${PROJECT_SOURCE_DIR}/examples/SodShock_3D)
file(MAKE_DIRECTORY ${kestrel_tools_dir}/task_dump)
set(kestrel_tools_env "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")

# ---- kestrel-make-glass ----------------------------------------------------------------------
# 16^3 particles, seed 1 (the default): the rms of rho/<rho> - 1 falls from 0.220 (the random
# load with its hard core of half a spacing) to 0.0049 after 50 steps and levels off at 0.0035
# (0.00346 after 300 steps), measured on 2 cores in about 2 s. --check fails the test unless it
# goes below 0.006 within 150 steps (the exit status decides; no output regex, which would
# make ctest ignore it).
add_test(NAME tools_make_glass
         COMMAND $<TARGET_FILE:kestrel-make-glass> --n 16 --dim 3 --steps 150 --tolerance 0.006
                 --threads 2 --check --output ${kestrel_tools_dir}/glass16.hdf5)
set_tests_properties(tools_make_glass PROPERTIES FIXTURES_SETUP tools_glass LABELS tools
                     TIMEOUT 120)

# The glass is a valid IC file on its own ...
add_test(NAME tools_glass_dry_run
         COMMAND $<TARGET_FILE:kestrel> --dry-run
                 -P InitialConditions:file_name:${kestrel_tools_dir}/glass16.hdf5
                 ${kestrel_sod3d_dir}/sodShock.yml)
set_tests_properties(tools_glass_dry_run PROPERTIES FIXTURES_REQUIRED tools_glass LABELS tools
                     TIMEOUT 60 PASS_REGULAR_EXPRESSION "particles: gas 4096")

# ... and tiles into the Sod tube: nx 64 with a 16^3 glass gives 4x2x2 tiles left, 2x1x1 right.
add_test(NAME tools_sod_glass_ics
         COMMAND ${KESTREL_PYTHON} ${kestrel_sod3d_dir}/makeIC.py --nx 64 --lattice glass
                 --glass ${kestrel_tools_dir}/glass16.hdf5
                 -o ${kestrel_tools_dir}/sod_glass64.hdf5)
set_tests_properties(tools_sod_glass_ics PROPERTIES FIXTURES_REQUIRED tools_glass
                     FIXTURES_SETUP tools_sod_glass LABELS tools TIMEOUT 60
                     ENVIRONMENT "${kestrel_tools_env}"
                     PASS_REGULAR_EXPRESSION "left 65536, right 8192, .*73728 particles")
add_test(NAME tools_sod_glass_dry_run
         COMMAND $<TARGET_FILE:kestrel> --dry-run
                 -P InitialConditions:file_name:${kestrel_tools_dir}/sod_glass64.hdf5
                 ${kestrel_sod3d_dir}/sodShock.yml)
set_tests_properties(tools_sod_glass_dry_run PROPERTIES FIXTURES_REQUIRED tools_sod_glass
                     LABELS tools TIMEOUT 60 PASS_REGULAR_EXPRESSION "particles: gas 73728")

# ---- plot_task_dump.py on the dump of step 2 of a 1152-particle Sod run ----------------------
add_test(NAME tools_task_dump_ics
         COMMAND ${KESTREL_PYTHON} ${kestrel_sod3d_dir}/makeIC.py --nx 16
                 -o ${kestrel_tools_dir}/task_dump/sod16.hdf5)
set_tests_properties(tools_task_dump_ics PROPERTIES FIXTURES_SETUP tools_task_dump_ics
                     LABELS tools TIMEOUT 60 ENVIRONMENT "${kestrel_tools_env}")
add_test(NAME tools_task_dump_run
         COMMAND $<TARGET_FILE:kestrel> --threads 2 --task-dump 2
                 -P InitialConditions:file_name:${kestrel_tools_dir}/task_dump/sod16.hdf5
                 -P TimeIntegration:time_end:0.04 ${kestrel_sod3d_dir}/sodShock.yml)
set_tests_properties(tools_task_dump_run PROPERTIES FIXTURES_REQUIRED tools_task_dump_ics
                     FIXTURES_SETUP tools_task_dump LABELS tools TIMEOUT 60
                     WORKING_DIRECTORY ${kestrel_tools_dir}/task_dump)
add_test(NAME tools_plot_task_dump
         COMMAND ${KESTREL_PYTHON} ${PROJECT_SOURCE_DIR}/tools/plot_task_dump.py
                 ${kestrel_tools_dir}/task_dump/task_dump_step_2_timings.txt
                 -o ${kestrel_tools_dir}/task_dump/task_dump_step_2.png)
set_tests_properties(tools_plot_task_dump PROPERTIES FIXTURES_REQUIRED tools_task_dump
                     LABELS tools TIMEOUT 60 ENVIRONMENT "${kestrel_tools_env}"
                     PASS_REGULAR_EXPRESSION "compute_force.*thread 0: idle.*wrote .*\\.png")

# ---- tools/bench: 4 steps of the 1152-particle Sod on 1 and 2 threads ------------------------
add_test(NAME tools_bench_smoke
         COMMAND ${KESTREL_PYTHON} ${PROJECT_SOURCE_DIR}/tools/bench sod --sizes 16 --steps 4
                 --threads 1,2 --kestrel $<TARGET_FILE:kestrel>
                 --scratch ${kestrel_tools_dir}/bench)
set_tests_properties(tools_bench_smoke PROPERTIES LABELS tools TIMEOUT 120
                     ENVIRONMENT "${kestrel_tools_env}"
                     PASS_REGULAR_EXPRESSION "\"benchmark\": \"sod3d\"")

# ---- Sedov: individual against global steps, with the energy-matched global run (16^3) ------
# examples/SedovBlast_3D/compare_time_steps.py end to end; it warns when the matched run misses
# the individual-step run's end energy.
add_test(NAME tools_sedov_compare_time_steps
         COMMAND ${KESTREL_PYTHON} ${PROJECT_SOURCE_DIR}/examples/SedovBlast_3D/compare_time_steps.py
                 --n 16 --threads 2 --no-variants --energy-matched
                 --kestrel $<TARGET_FILE:kestrel>
                 --work-dir ${kestrel_tools_dir}/bench_sedov/sedov_n16)
set_tests_properties(tools_sedov_compare_time_steps PROPERTIES LABELS tools TIMEOUT 180 PROCESSORS 2
                     ENVIRONMENT "${kestrel_tools_env}" FIXTURES_SETUP tools_sedov_compare
                     PASS_REGULAR_EXPRESSION "global step with blast energy [0-9.]+: ends at"
                     FAIL_REGULAR_EXPRESSION "warning|Traceback")
# ... and tools/bench's error-versus-cost chart from that run (where tools/bench sedov --n 16
# would have put it): both time steppings' points, and a size without runs left out.
add_test(NAME tools_bench_sedov_chart
         COMMAND ${KESTREL_PYTHON} ${PROJECT_SOURCE_DIR}/tools/bench sedov --n 16,24 --chart-only
                 --scratch ${kestrel_tools_dir}/bench_sedov)
set_tests_properties(tools_bench_sedov_chart PROPERTIES LABELS tools TIMEOUT 60
                     ENVIRONMENT "${kestrel_tools_env}" FIXTURES_REQUIRED tools_sedov_compare
                     PASS_REGULAR_EXPRESSION
                     "24\\^3 left out.*16\\^3 +individual.*16\\^3 +global.*wrote .*error_cost.png"
                     FAIL_REGULAR_EXPRESSION "Traceback")
