# pendant::model: the 5-DoF spherical double pendulum and the platform kinds (pure, Eigen only).
add_library(pendant_model src/pendulum.cpp src/platform.cpp)
add_library(pendant::model ALIAS pendant_model)
target_include_directories(pendant_model PUBLIC include)
target_link_libraries(pendant_model PUBLIC Eigen3::Eigen PRIVATE pendant::warnings)

# YAML loader for PendulumParams (separate so the model itself stays free of file I/O).
add_library(pendant_model_config config/model_config.cpp)
add_library(pendant::model_config ALIAS pendant_model_config)
target_include_directories(pendant_model_config PUBLIC config/include)
target_link_libraries(pendant_model_config PUBLIC pendant::model pendant::config PRIVATE pendant::warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
