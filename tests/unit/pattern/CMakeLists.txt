# lola_pattern: polynomial algebra, evaluation against the polynomials and finite differences,
# the contact schedule, plan validation errors, the WalkingPlan round trip, the revision
# switch, and no allocation while evaluating or reading a message.
add_executable(pattern_test
  plan_follower_test.cpp
  polynomial_test.cpp
  translators_test.cpp
  validation_test.cpp
  walking_pattern_test.cpp)
target_link_libraries(pattern_test PRIVATE lola_pattern GTest::gtest GTest::gtest_main)
lola_target_warnings(pattern_test)
gtest_discover_tests(pattern_test TEST_PREFIX "pattern." PROPERTIES LABELS unit TIMEOUT 60)

# Own executable: it replaces malloc & co. to count every heap allocation.
add_executable(pattern_no_allocation_test no_allocation_test.cpp)
target_link_libraries(pattern_no_allocation_test PRIVATE lola_pattern lola_test_allocation_counter GTest::gtest
                      GTest::gtest_main)
lola_target_warnings(pattern_no_allocation_test)
gtest_discover_tests(pattern_no_allocation_test TEST_PREFIX "pattern." PROPERTIES LABELS unit
                     TIMEOUT 60)
