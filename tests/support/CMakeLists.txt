# Test support shared by unit tests: the heap-allocation guard (replaces the test binary's global
# operator new/delete; works under ASan too, whose malloc it calls).
add_library(pendant_allocation_guard STATIC src/allocation_guard.cpp)
add_library(pendant::allocation_guard ALIAS pendant_allocation_guard)
target_include_directories(pendant_allocation_guard PUBLIC include)
target_link_libraries(pendant_allocation_guard PRIVATE pendant::warnings)
