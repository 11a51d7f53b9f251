# Bad input (issue 7): malformed configs (unit: no bus, parallel-safe), unknown flags, a rogue
# participant and random datagrams on a running graph (integration, RUN_SERIAL). Domains 80-84
# (tests/CMakeLists.txt): 80 the config cases (only the missing-profile case makes a
# participant, and it never matches), 81 the rogue, 82 the random datagrams.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

execute_process(COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/config_cases.py --list
                OUTPUT_VARIABLE bad_input_cases OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE bad_input_list_rc)
if(NOT bad_input_list_rc EQUAL 0)
  message(FATAL_ERROR "tests/fault/bad_input/config_cases.py --list failed")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/config_cases.py)
string(REPLACE "\n" ";" bad_input_cases "${bad_input_cases}")
foreach(case IN LISTS bad_input_cases)
  add_test(NAME bad_input.config.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/config_cases.py
                   --build-dir ${PROJECT_BINARY_DIR} ${case})
  set_tests_properties(bad_input.config.${case} PROPERTIES LABELS unit TIMEOUT 90
                       ENVIRONMENT "LOLA_DOMAIN=80;SKIP_DEFAULT_XML_FILE=1")
endforeach()

add_test(NAME bad_input.unknown_flags
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/unknown_flags.py
                 --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(bad_input.unknown_flags PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "LOLA_DOMAIN=80;SKIP_DEFAULT_XML_FILE=1")

add_executable(bad_input_rogue rogue.cpp)
target_link_libraries(bad_input_rogue PRIVATE lola_bus lola_device lola_model)
target_compile_definitions(bad_input_rogue PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(bad_input_rogue)

# A six-to-nine-process graph each: RUN_SERIAL.
add_test(NAME bad_input.rogue_participant
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/rogue_graph.py --domain 81
                 --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(bad_input.rogue_participant PROPERTIES LABELS integration RUN_SERIAL TRUE
                     TIMEOUT 600 ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
add_test(NAME bad_input.random_datagrams
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/random_datagrams.py --domain 82
                 --seconds 8 --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(bad_input.random_datagrams PROPERTIES LABELS integration RUN_SERIAL TRUE
                     TIMEOUT 600 ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
