# Self-gravity: multipole algebra, softening, external potentials, FMM against direct
# summation, determinism, time integration.
kestrel_add_gtest(test_gravity test_gravity.cpp)
target_link_libraries(test_gravity PRIVATE kestrel_tasks)
