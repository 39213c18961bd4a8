pendant_add_gtest(NAME allocation_geometry_test SOURCES geometry_test.cpp
  LINK pendant::allocation LABELS unit TIMEOUT 30)
pendant_add_gtest(NAME allocation_allocator_test SOURCES allocator_test.cpp
  LINK pendant::allocation pendant::allocation_guard LABELS unit TIMEOUT 60)
