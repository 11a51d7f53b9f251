# DDS types: fastddsgen (2.3, -typeros2) turns every idl/lola_msgs/msg/*.idl into C++ at build
# time. One command generates all files at once, because fastddsgen regenerates included
# IDLs too and parallel per-file commands would race on them.
file(GLOB LOLA_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lola_msgs/msg/*.idl)
set(LOLA_GENERATED_ROOT ${CMAKE_BINARY_DIR}/generated)
set(LOLA_GENERATED_DIR ${LOLA_GENERATED_ROOT}/lola_msgs/msg)

set(LOLA_GENERATED_SOURCES "")
set(LOLA_GENERATED_FILES "")
foreach(idl ${LOLA_IDL_FILES})
  get_filename_component(type_name ${idl} NAME_WE)
  list(APPEND LOLA_GENERATED_SOURCES
       ${LOLA_GENERATED_DIR}/${type_name}.cxx ${LOLA_GENERATED_DIR}/${type_name}PubSubTypes.cxx)
  list(APPEND LOLA_GENERATED_FILES
       ${LOLA_GENERATED_DIR}/${type_name}.h ${LOLA_GENERATED_DIR}/${type_name}PubSubTypes.h)
endforeach()

set(LOLA_IDL_RELATIVE "")
foreach(idl ${LOLA_IDL_FILES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${idl})
  list(APPEND LOLA_IDL_RELATIVE ${rel})
endforeach()

add_custom_command(
  OUTPUT ${LOLA_GENERATED_SOURCES} ${LOLA_GENERATED_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LOLA_GENERATED_DIR}
  COMMAND ${LOLA_FASTDDSGEN} -typeros2 -replace -d ${LOLA_GENERATED_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
          ${LOLA_IDL_RELATIVE} > ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen.log
  DEPENDS ${LOLA_IDL_FILES}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "fastddsgen: generating lola_msgs from ${CMAKE_CURRENT_SOURCE_DIR}/lola_msgs/msg"
  VERBATIM)

add_library(lola_msgs STATIC ${LOLA_GENERATED_SOURCES})
target_include_directories(lola_msgs SYSTEM PUBLIC ${LOLA_GENERATED_ROOT})
target_link_libraries(lola_msgs PUBLIC fastrtps fastcdr)
