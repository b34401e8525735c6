# Self-gravity: multipole algebra, softening, external potentials, FMM against direct
# summation, determinism, time integration.
# The Plummer sphere's energy test integrates 2000 particles for 4 time units: 2.3 s in the
# Release build, 47 s under the sanitizers (measured 2026-12-13), which leave it out.
kestrel_add_gtest(test_gravity test_gravity.cpp
                  LONG GravitySolver.PlummerSphereConservesEnergyWithIndividualSteps)
target_link_libraries(test_gravity PRIVATE kestrel_tasks)
