# pendant::socketcan: CAN_RAW adapter (Linux SocketCAN) for pendant::dronecan frames.
add_library(pendant_socketcan src/socketcan.cpp)
add_library(pendant::socketcan ALIAS pendant_socketcan)
target_include_directories(pendant_socketcan PUBLIC include)
target_link_libraries(pendant_socketcan PUBLIC pendant::dronecan pendant::clock PRIVATE pendant::warnings)

# Drop policy on a full transmit queue, natively (a datagram socketpair stands in for the bus).
pendant_add_gtest(NAME socketcan_unit_test SOURCES test/socketcan_unit_test.cpp
  LINK pendant::socketcan LABELS unit TIMEOUT 30)
# Real CAN_RAW on vcan0: natively where the kernel has CAN, through user-mode-linux otherwise.
pendant_add_gtest(NAME socketcan_vcan_test SOURCES test/socketcan_vcan_test.cpp
  LINK pendant::socketcan LABELS can VCAN TIMEOUT 90)
