# pendant::rt: what every process shares at run time: the monotonic clock, the lifecycle state
# machine and real-time setup (mlockall, SCHED_FIFO, affinity); SIGINT/SIGTERM shutdown is dds::StopOnSignal.
# pendant::clock: the one clock module (pendant/rt/clock.hpp), header-only and dependency-free so
# that low-level libraries (socketcan, dds) can use it without the config reader.
add_library(pendant_clock INTERFACE)
add_library(pendant::clock ALIAS pendant_clock)
target_include_directories(pendant_clock INTERFACE include)

add_library(pendant_rt src/lifecycle.cpp src/realtime.cpp)
add_library(pendant::rt ALIAS pendant_rt)
target_include_directories(pendant_rt PUBLIC include)
target_link_libraries(pendant_rt PUBLIC pendant::clock pendant::config Threads::Threads
                      PRIVATE pendant::warnings)

pendant_add_gtest(NAME rt_test SOURCES test/lifecycle_test.cpp test/realtime_test.cpp
                  test/clock_test.cpp LINK pendant::rt LABELS unit)
