# Pendant: control stack for cable-suspended aerial platforms.
# One build for everything: pure core libraries, the DDS/CAN runtime, services, plant_sim, tools,
# benchmarks, fuzz targets and tests. Presets (CMakePresets.json) choose release / debug / asan / tsan /
# fuzz. Every executable lands in <build>/bin.
cmake_minimum_required(VERSION 3.25)
project(pendant VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(PendantOptions)   # warnings, sanitizers, component selection
include(PendantTesting)   # pendant_add_gtest / pendant_add_test with labels

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
if(PENDANT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PENDANT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

# Every top-level folder that holds code adds its children (see pendant_add_children in
# cmake/PendantOptions.cmake), so a new module is a new folder with a CMakeLists.txt and nothing else.
foreach(top idl core runtime services plant_sim tools bench fuzz tests deploy launch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${top}/CMakeLists.txt)
    pendant_add_component(${top})
  endif()
endforeach()
