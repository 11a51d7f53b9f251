add_subdirectory(bus)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/compose/CMakeLists.txt)
  add_subdirectory(compose)
endif()
