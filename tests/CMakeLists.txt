find_package(GTest REQUIRED)
include(GoogleTest)

# Test domain ids (each ctest test runs in its own process, in parallel with others):
#   101-119 tests/unit/bus, 120-139 tests/integration/bus, 150-199 tests/integration/compose.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/CMakeLists.txt)
  add_subdirectory(support)
endif()
add_subdirectory(unit)
add_subdirectory(integration)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
