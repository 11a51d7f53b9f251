# lola_hardware_protocol: round trips, the CRC-32, the byte layout, every rejection reason,
# sequence tracking, agreement with the DDS device types, no allocation, and the parser's
# robustness over a million random and mutated datagrams — the latter again in a copy built
# with AddressSanitizer and UndefinedBehaviorSanitizer (library sources compiled in).
set(HARDWARE_PROTOCOL_TESTS frames_test.cpp sequence_tracker_test.cpp robustness_test.cpp
                            link_test.cpp)

add_executable(hardware_protocol_test ${HARDWARE_PROTOCOL_TESTS} idl_agreement_test.cpp)
target_link_libraries(hardware_protocol_test PRIVATE lola_hardware_protocol lola_msgs GTest::gtest
                      GTest::gtest_main)
lola_target_warnings(hardware_protocol_test)
gtest_discover_tests(hardware_protocol_test TEST_PREFIX "hardware_protocol." PROPERTIES LABELS unit
                     TIMEOUT 60)

# Own executable: it replaces malloc & co. to count every heap allocation.
add_executable(hardware_protocol_no_allocation_test no_allocation_test.cpp)
target_link_libraries(hardware_protocol_no_allocation_test PRIVATE lola_hardware_protocol lola_hardware_udp
                      lola_test_allocation_counter GTest::gtest GTest::gtest_main)
lola_target_warnings(hardware_protocol_no_allocation_test)
gtest_discover_tests(hardware_protocol_no_allocation_test TEST_PREFIX "hardware_protocol."
                     PROPERTIES LABELS unit TIMEOUT 60)

# The same tests on a sanitized copy of the library: any memory error or undefined behaviour
# aborts the test (no recovery), so ctest fails on it.
set(LOLA_SANITIZE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
add_executable(hardware_protocol_sanitized_test ${HARDWARE_PROTOCOL_TESTS}
                                                ${LOLA_HARDWARE_PROTOCOL_SOURCES})
target_include_directories(hardware_protocol_sanitized_test PRIVATE
                           ${LOLA_HARDWARE_PROTOCOL_INCLUDE_DIR})
target_compile_options(hardware_protocol_sanitized_test PRIVATE ${LOLA_SANITIZE})
target_link_options(hardware_protocol_sanitized_test PRIVATE ${LOLA_SANITIZE})
target_link_libraries(hardware_protocol_sanitized_test PRIVATE GTest::gtest GTest::gtest_main)
lola_target_warnings(hardware_protocol_sanitized_test)
gtest_discover_tests(hardware_protocol_sanitized_test TEST_PREFIX "hardware_protocol_sanitized."
                     PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# The UDP endpoint on loopback sockets (ephemeral ports: parallel tests never collide).
add_executable(hardware_udp_test udp_endpoint_test.cpp)
target_link_libraries(hardware_udp_test PRIVATE lola_hardware_udp GTest::gtest GTest::gtest_main)
lola_target_warnings(hardware_udp_test)
gtest_discover_tests(hardware_udp_test TEST_PREFIX "hardware_udp." PROPERTIES LABELS unit
                     TIMEOUT 60)
