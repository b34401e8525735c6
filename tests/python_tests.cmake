# Python tests: the reference solutions, IC writer and scene scripts of tools/kestrel_py and
# examples/ (Debian's python with numpy, scipy, h5py, matplotlib; KESTREL_PYTHON is set in
# cmake/KestrelDependencies.cmake).
# They test python code only, so the sanitizer build (tools/test sanitize) does not repeat them.
if(KESTREL_SANITIZE)
  return()
endif()
add_test(NAME python_reference_solutions
         COMMAND ${KESTREL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_reference_solutions.py)
set_tests_properties(python_reference_solutions PROPERTIES
  ENVIRONMENT "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300
  LABELS python)

# The gravity scenes' python side: distribution functions, potentials, radial periods, samplers,
# and each scene's makeIC/analyse on fake runs.
add_test(NAME python_gravity_scenes
         COMMAND ${KESTREL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_gravity_scenes.py)
set_tests_properties(python_gravity_scenes PROPERTIES
  ENVIRONMENT "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300
  LABELS python)
