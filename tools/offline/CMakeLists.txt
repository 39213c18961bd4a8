# pendant-offline: offline closed loop (nonlinear model + controller + bounded allocation) and its
# plotting script. The loop itself is the library pendant::offline (no I/O) so tests can call it.
add_library(pendant_offline src/simulation.cpp src/delay_sweep.cpp)
add_library(pendant::offline ALIAS pendant_offline)
target_include_directories(pendant_offline PUBLIC include)
target_link_libraries(pendant_offline PUBLIC pendant::model pendant::allocation pendant::control
  pendant::estimation_sim pendant::metrics PRIVATE pendant::warnings)

add_executable(pendant-offline src/main.cpp)
target_link_libraries(pendant-offline PRIVATE pendant::offline pendant::model_config pendant::control_config
  pendant::estimation_config pendant::sensors_config
  pendant::config nlohmann_json::nlohmann_json CLI11::CLI11 pendant::warnings)
target_compile_definitions(pendant-offline PRIVATE
  PENDANT_OFFLINE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_offline.py")
# The script sits beside the executable so an installed or copied bin/ keeps working.
configure_file(plot_offline.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/plot_offline.py COPYONLY)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
