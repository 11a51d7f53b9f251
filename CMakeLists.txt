cmake_minimum_required(VERSION 3.16)
project(lola_walking VERSION 0.1.0 DESCRIPTION "Model-based predictive bipedal walking stabilization" LANGUAGES CXX)

# Release by default: the controllers and the probe are measured, not debugged, by default.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(LOLA_BUILD_TESTS "Build the GoogleTest suites" ON)

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_program(LOLA_FASTDDSGEN fastddsgen REQUIRED)

# Warnings apply to the project's own code only (generated DDS code is included as SYSTEM).
function(lola_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

add_subdirectory(idl)
add_subdirectory(components/config)
add_subdirectory(components/bus)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/components/model/CMakeLists.txt)
  add_subdirectory(components/model)
endif()
if(TARGET lola_model)
  add_subdirectory(components/device)
endif()
# Components of the walking controller (each builds when its folder is there).
foreach(component pattern planner local_stabilizer_ik hal mpc_stabilizer observer hardware_protocol
                  hardware_bridge)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/components/${component}/CMakeLists.txt)
    add_subdirectory(components/${component})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/simulator/CMakeLists.txt)
  add_subdirectory(simulator)
endif()
add_subdirectory(tools/bus_probe)
if(TARGET lola_model)
  add_subdirectory(tools/scenario)
  add_subdirectory(tools/closed_loop)
  add_subdirectory(components/record)
endif()

if(LOLA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
