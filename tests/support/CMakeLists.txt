# Helpers for the multi-process tests: child processes with captured output, deadlines,
# temporary directories, a small JSON reader.
add_library(lola_test_support STATIC
  src/process.cpp
  src/files.cpp
  src/json.cpp)
target_include_directories(lola_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_test_support PUBLIC Threads::Threads)
lola_target_warnings(lola_test_support)
