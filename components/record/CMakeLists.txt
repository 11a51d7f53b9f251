# record: library lola_record_core (row assembly and the CSV writer, no DDS) and the process
# lola_record, which logs the main signals of every ground-truth tick to record.csv and every
# stabilizer output to stabilizer.csv
# (README.md lists its ports and columns; tools/plot_record.py plots it).
add_library(lola_record_core
  src/planned_motion.cpp
  src/record_writer.cpp
  src/row_assembler.cpp
  src/stabilizer_writer.cpp)
target_include_directories(lola_record_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_record_core PUBLIC lola_pattern)
lola_target_warnings(lola_record_core)

add_executable(lola_record src/main.cpp src/node.cpp)
target_link_libraries(lola_record PRIVATE lola_record_core lola_bus)
lola_target_warnings(lola_record)
