# One warnings target that every project target links (STYLE.md point 8).
add_library(caustics_warnings INTERFACE)
target_compile_options(caustics_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wimplicit-fallthrough)
# -Wnull-dereference is left out: GCC 12 reports it inside libstdc++ at -O3 (false positives).

# Release flags shared by all targets. -ffast-math is avoided on purpose: the CPU reference must
# round like the GPU's IEEE floats, and NaN checks must keep working.
add_library(caustics_options INTERFACE)
target_compile_options(caustics_options INTERFACE $<$<CONFIG:Release>:-O3>)
if(CAUSTICS_NATIVE)
  target_compile_options(caustics_options INTERFACE -march=native)
endif()
