find_package(GTest REQUIRED)
include(GoogleTest)

# Test domain ids (each ctest test runs in its own process, in parallel with others):
#   101-119 unit/bus           120-129 integration/bus       130-135, 143 integration/sim
#   136-139 integration/scenario 140-142 integration/hal     144 unit/observer (node)
#   150-199 integration/compose
#   1-4, 8-9 integration/walking, 5-6 integration/planner, 7 integration/record,
#   100 integration/envelope (below the ephemeral port range 32768+, which domains above ~101
#   reach: a port taken by an outgoing socket can stall discovery); compose allocates 10-99
#   for runs without --domain.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/CMakeLists.txt)
  add_subdirectory(support)
endif()
add_subdirectory(unit)
add_subdirectory(integration)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
