# Two hosts (issue 7): push_in_place with the device side and the controllers in two Linux
# network namespaces joined by a veth pair, UDP only (`deploy/compose run --two-hosts`,
# deploy/launcher/netns.py; tests/fault/two_hosts/README.md). Needs root to create the
# namespaces: without the rights the tests fail and say so (the issue counts a skip as a
# failure). Domains 93 (lockstep) and 94 (realtime). RUN_SERIAL: the eight-process graph, one
# run in realtime (about 1.5-2 min together).
add_executable(two_hosts_test two_hosts_test.cpp)
target_link_libraries(two_hosts_test PRIVATE lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(two_hosts_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(two_hosts_test lola_sim lola_hal lola_planner lola_local_stabilizer_ik lola_record
                 lola_scenario lola_observer lola_mpc_stabilizer)
lola_target_warnings(two_hosts_test)
gtest_discover_tests(two_hosts_test PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
