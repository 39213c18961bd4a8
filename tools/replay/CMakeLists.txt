# pendant-replay: imu_ingest, estimator and controller re-run on a pendant-record MCAP file.
# pendant::replay is the pure part (stages and comparison); load.cpp decodes the file's CDR with
# the generated type support (no DDS).
add_library(pendant_replay src/replay.cpp src/load.cpp)
add_library(pendant::replay ALIAS pendant_replay)
target_include_directories(pendant_replay PUBLIC include)
target_link_libraries(pendant_replay PUBLIC pendant::msg pendant::config
                      PRIVATE pendant::mcap pendant::ingest_config pendant::estimation_config
                      pendant::control_config pendant::model_config pendant::controller_switch
                      pendant::estimation_wire pendant::ingest_wire pendant::warnings)

add_executable(pendant-replay src/main.cpp)
target_link_libraries(pendant-replay PRIVATE pendant::replay CLI11::CLI11 nlohmann_json::nlohmann_json
                      pendant::warnings)
target_compile_definitions(pendant-replay PRIVATE PENDANT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           PENDANT_REPLAY_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_replay.py")
install(TARGETS pendant-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
