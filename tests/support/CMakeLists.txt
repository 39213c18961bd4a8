# Test support shared by unit tests: the heap-allocation guard (replaces the test binary's global
# operator new/delete; works under ASan too, whose malloc it calls).
add_library(pendant_allocation_guard STATIC src/allocation_guard.cpp)
add_library(pendant::allocation_guard ALIAS pendant_allocation_guard)
target_include_directories(pendant_allocation_guard PUBLIC include)
target_link_libraries(pendant_allocation_guard PRIVATE pendant::warnings)

# The guard counts what it claims (a known allocation of each kind counts once).
pendant_add_gtest(NAME allocation_guard_test SOURCES test/allocation_guard_test.cpp
                  LINK pendant::allocation_guard LABELS unit)
