# pendant::control: LQR (CARE solver, controllability, linearisation), PD+, the Controller interface
# and its factory. Pure: Eigen only, no I/O.
add_library(pendant_control src/lqr.cpp src/pdplus.cpp src/controller.cpp src/delay.cpp
  src/delay_design.cpp)
add_library(pendant::control ALIAS pendant_control)
target_include_directories(pendant_control PUBLIC include)
target_link_libraries(pendant_control PUBLIC pendant::model PRIVATE pendant::warnings)

# YAML loader for ControlParams (separate so the controllers stay free of file I/O).
add_library(pendant_control_config config/src/control_config.cpp)
add_library(pendant::control_config ALIAS pendant_control_config)
target_include_directories(pendant_control_config PUBLIC config/include)
target_link_libraries(pendant_control_config PUBLIC pendant::control pendant::config PRIVATE pendant::warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
