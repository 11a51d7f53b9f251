find_package(GTest REQUIRED)
include(GoogleTest)

# Test domain ids (each ctest test runs in its own process, in parallel with others):
#   101-119 unit/bus           120-129 integration/bus       130-135, 143, 145-148 integration/sim
#   136-139 integration/scenario 140-142 integration/hal     144 unit/observer (node)
#   150-199 integration/compose
#   1-4, 8 integration/walking, 5-6, 9 integration/planner, 7 integration/record,
#   78 integration/hardware_bridge (the bridge killed; link ports 2780/2781), 79 integration/record (recording without loss)
#   80-84 fault/bad_input (80: config cases, no matching; 81: rogue participant; 82: random datagrams)
#   85-89 fault/kill (the fault-injection suite, RUN_SERIAL)
#   90-92 integration/security (90: push_in_place --secure, 91: intruders, 92: a missing file)
#   93-94 fault/two_hosts (93: lockstep, 94: realtime; two network namespaces, needs root)
#   95-96 integration/hardware_bridge (95: --device hw, whose UDP link uses ports 2950/2951;
#   96: --device sim), 97-98 integration/mpc (Fig. 4), 100 integration/envelope (below the ephemeral port range 32768+, which domains above ~101
#   reach: a port taken by an outgoing socket can stall discovery); compose allocates 10-99
#   for runs without --domain.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/CMakeLists.txt)
  add_subdirectory(support)
endif()
add_subdirectory(unit)
add_subdirectory(integration)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fault/CMakeLists.txt)
  add_subdirectory(fault)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
