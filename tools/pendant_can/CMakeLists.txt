# pendant-can: encode DroneCAN messages to cansend lines, decode candump/cansend lines.
add_executable(pendant_can_cli main.cpp)
set_target_properties(pendant_can_cli PROPERTIES OUTPUT_NAME pendant-can)
target_link_libraries(pendant_can_cli PRIVATE pendant::dronecan CLI11::CLI11 pendant::warnings)

pendant_add_test(NAME pendant_can_cli_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:pendant_can_cli> LABELS unit TIMEOUT 30)
