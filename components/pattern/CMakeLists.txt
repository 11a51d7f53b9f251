# lola_pattern: the ideal walking pattern w_id as every consumer evaluates it (WalkingPattern),
# its checks, the WalkingPlan message translators and the revision switch (PlanFollower).
# No DDS entities: only the generated lola_msgs types.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(lola_pattern
  src/message_translators.cpp
  src/plan_follower.cpp
  src/polynomial.cpp
  src/validation.cpp
  src/walking_pattern.cpp)
target_include_directories(lola_pattern PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_pattern PUBLIC Eigen3::Eigen lola_msgs)
lola_target_warnings(lola_pattern)
