# pendant::dronecan: DroneCAN (UAVCAN v0) codec. Pure: no sockets, no files, no heap per frame.
add_library(pendant_dronecan src/codec.cpp src/decoder.cpp)
add_library(pendant::dronecan ALIAS pendant_dronecan)
target_include_directories(pendant_dronecan PUBLIC include)
target_link_libraries(pendant_dronecan PRIVATE pendant::warnings)

pendant_add_gtest(NAME dronecan_codec_test SOURCES test/codec_test.cpp test/decoder_test.cpp
  LINK pendant::dronecan pendant::allocation_guard LABELS unit TIMEOUT 30)

# Fuzz builds: instrument the codec itself for coverage (the fuzz target links -fsanitize=fuzzer).
if(PENDANT_FUZZ)
  target_compile_options(pendant_dronecan PRIVATE -fsanitize=fuzzer-no-link)
endif()
