# Layer 5: task kinds, graph building, activation and execution on oneTBB.
add_library(kestrel_tasks STATIC
  task_graph.cpp
  gravity_forces.cpp
  gravity_forces_order_1to4.cpp
  gravity_forces_order_5.cpp
  gravity_forces_order_6.cpp
  gravity_solver.cpp
  sph_solver.cpp
  sph_solver_1d.cpp
  sph_solver_2d.cpp
  sph_solver_3d.cpp)
target_include_directories(kestrel_tasks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kestrel_tasks PUBLIC kestrel_traversal kestrel_physics kestrel_domain
                                           kestrel_core TBB::tbb)
# The FMM's unrolled expansion sums (orders 5 and 6 most) exceed GCC's variable-tracking limit
# in builds with debug information (the sanitizer build), which then compiles the file twice.
set_source_files_properties(gravity_forces_order_1to4.cpp gravity_forces_order_5.cpp
                            gravity_forces_order_6.cpp PROPERTIES COMPILE_OPTIONS
                            "$<$<CXX_COMPILER_ID:GNU>:-fno-var-tracking-assignments>")
