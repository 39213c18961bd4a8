# allocator_test: 0.3 s in Release, ~30 s in Debug+ASan on a loaded 2-core machine (brute force).
pendant_add_gtest(NAME allocation_geometry_test SOURCES geometry_test.cpp
  LINK pendant::allocation LABELS unit TIMEOUT 30)
pendant_add_gtest(NAME allocation_allocator_test SOURCES allocator_test.cpp
  LINK pendant::allocation pendant::allocation_guard LABELS unit TIMEOUT 180)
