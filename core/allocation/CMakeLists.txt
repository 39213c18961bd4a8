# pendant::allocation: rotor geometry of the three platforms and the bounded thrust allocator
# (pure: Eigen only, no I/O).
add_library(pendant_allocation src/geometry.cpp src/allocator.cpp)
add_library(pendant::allocation ALIAS pendant_allocation)
target_include_directories(pendant_allocation PUBLIC include)
target_link_libraries(pendant_allocation PUBLIC pendant::model pendant::motor PRIVATE pendant::warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
