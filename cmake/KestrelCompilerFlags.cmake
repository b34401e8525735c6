# Compiler flags shared by every Kestrel target, collected on one interface target.
add_library(kestrel_flags INTERFACE)
target_compile_options(kestrel_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wno-missing-field-initializers)  # designated initializers rely on member defaults

# Release: -O3 and the host's vector ISA. No -ffast-math: the tests compare against brute force
# to round-off and demand bitwise identical results for any thread count. -fno-math-errno and
# -fno-trapping-math change no result (no reassociation, no contraction beyond -O3's): they only
# let the compiler if-convert sqrt and guarded divisions so the neighbour loops vectorise.
target_compile_options(kestrel_flags INTERFACE -fno-math-errno -fno-trapping-math)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(KESTREL_NATIVE)
  target_compile_options(kestrel_flags INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:-march=native>)
endif()

if(KESTREL_SANITIZE)
  # -O1 with line tables only: stack traces keep file and line, and the build takes half the
  # time of -O2 -g (measured 2026-12-13: the 3D SPH solver 68 s against 136 s), which is what
  # keeps CI inside its budget; the tests run slower under -O1, but by less than that.
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  target_compile_options(kestrel_flags INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(kestrel_flags INTERFACE -fsanitize=address,undefined)
endif()
