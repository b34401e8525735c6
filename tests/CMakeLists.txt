# Kestrel's tests: GoogleTest executables and end-to-end/python checks, all run by ctest.
# Each tests/<topic>_tests.cmake registers its own tests with the helpers below, so no central
# list is kept in sync by hand.

# A GoogleTest executable linked to every library layer, registered with ctest.
# kestrel_add_gtest(name sources... [LONG gtest_pattern]): with LONG, the tests matching the
# pattern (gtest's --gtest_filter syntax) are a ctest entry of their own, name_long, labelled
# `long` (so it runs beside the rest, and the sanitizer suite, `ctest -LE long`, leaves it out).
function(kestrel_add_gtest name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LONG" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE kestrel_app kestrel_io kestrel_domain kestrel_physics
                                        kestrel_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    KESTREL_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    KESTREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KESTREL_EXECUTABLE="$<TARGET_FILE:kestrel>")
  if(arg_LONG)
    add_test(NAME ${name} COMMAND ${name} --gtest_filter=-${arg_LONG})
    add_test(NAME ${name}_long COMMAND ${name} --gtest_filter=${arg_LONG})
    set_tests_properties(${name}_long PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                                                 LABELS long)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# A helper program that tests run (IC makers, snapshot writers).
function(kestrel_add_executable_for_tests name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kestrel_app kestrel_io kestrel_domain kestrel_physics
                                        kestrel_core)
endfunction()

file(GLOB kestrel_test_fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_tests.cmake)
list(SORT kestrel_test_fragments)
foreach(fragment IN LISTS kestrel_test_fragments)
  include(${fragment})
endforeach()

# The longest tests first. `ctest -j` starts tests in descending COST, and a fresh build
# folder (CI's) has no timings of its own to go by. In the order of this list the three gtest
# suites below started last in the sanitizer suite, and ran on while the other core waited.
# The costs are the seconds measured on this 2-core machine (2026-12-25, docs/performance.md,
# "Test suites"), under the sanitizers or in Release.
if(KESTREL_SANITIZE)
  set(kestrel_test_costs test_gravity 82 test_individual_steps 59 test_sph_engine 45
                         tools_sedov_compare_time_steps 15 scene_sedov_3d 14)
else()
  set(kestrel_test_costs python_gravity_scenes 37 test_individual_steps 12
                         scene_hernquist_3d 12 scene_plummer_3d 11 scene_evrard_3d 10
                         python_reference_solutions 10)
endif()
while(kestrel_test_costs)
  list(POP_FRONT kestrel_test_costs test cost)
  if(TEST ${test})
    set_tests_properties(${test} PROPERTIES COST ${cost})
  endif()
endwhile()
