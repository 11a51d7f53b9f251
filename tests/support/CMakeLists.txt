# Helpers for the multi-process tests: child processes with captured output, deadlines,
# temporary directories, a small JSON reader.
add_library(lola_test_support STATIC
  src/process.cpp
  src/files.cpp
  src/json.cpp
  src/compose_run.cpp)
target_include_directories(lola_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_test_support PUBLIC Threads::Threads)
lola_target_warnings(lola_test_support)

# Only for the no-allocation test executables: it replaces malloc & co. to count calls.
add_library(lola_test_allocation_counter STATIC src/allocation_counter.cpp)
target_include_directories(lola_test_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
lola_target_warnings(lola_test_allocation_counter)
