# Integration tests of deploy/compose with the real bus probe. One ctest test per case, each
# with its own DDS domain (see compose_test.cpp) and a deadline.
add_executable(compose_integration_tests compose_test.cpp)
target_link_libraries(compose_integration_tests PRIVATE lola_test_support GTest::gtest
                                                        GTest::gtest_main)
target_compile_definitions(compose_integration_tests PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_bus_probe>"
  COMPOSE_TEST_GRAPHS="${CMAKE_CURRENT_SOURCE_DIR}/graphs")
lola_target_warnings(compose_integration_tests)
add_dependencies(compose_integration_tests lola_bus_probe)

# compose_test(<gtest name> <timeout s> [RUN_SERIAL])
function(compose_test gtest_name timeout)
  add_test(NAME compose.${gtest_name}
           COMMAND compose_integration_tests --gtest_filter=${gtest_name})
  set_tests_properties(compose.${gtest_name} PROPERTIES TIMEOUT ${timeout} LABELS integration)
  if(ARGN STREQUAL "RUN_SERIAL")
    set_tests_properties(compose.${gtest_name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

compose_test(ComposeTest.TwoProbesComeUpInDependencyOrderAndEcho 120)
compose_test(ComposeTest.KilledPongIsRespawnedWithinASecondAndEchoesResume 180)
compose_test(ComposeTest.RequiredComponentThatKeepsDyingStopsTheGraph 90)
# Compares snapshots of /dev/shm: no other test may run meanwhile.
compose_test(ComposeTest.SigintLeavesNoProcessAndNoSharedMemoryFile 180 RUN_SERIAL)
compose_test(ComposeTest.RestartVerbStartsANewProcessAndDownStopsTheGraph 180)
compose_test(ComposeTest.UsageErrorsExitWith2 90)
foreach(case UnknownKey MissingExecutable BadRestartPolicy YamlSyntaxError DependencyCycle
             UnknownVariable StopTimeoutNotPositive)
  compose_test(Compose/MalformedGraphTest.IsRejectedWithFileLineAndKey/${case} 60)
endforeach()
