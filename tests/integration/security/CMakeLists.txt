# DDS Security of the graph (deploy/security/README.md): push_in_place passes with
# `compose run --secure` (domain 90), a participant without a certificate and one without the
# permission for control/joint_command get nothing in and nothing out of a running secure
# graph (91), a missing security file stops a node naming it (92). RUN_SERIAL: the first two
# run the eight-process graph.
add_executable(security_test security_test.cpp)
target_link_libraries(security_test PRIVATE lola_bus lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(security_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(security_test lola_sim lola_hal lola_planner lola_local_stabilizer_ik lola_record
                 lola_scenario lola_observer lola_mpc_stabilizer)
lola_target_warnings(security_test)
gtest_discover_tests(security_test PROPERTIES
                     LABELS integration TIMEOUT 420 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
