# DroneCAN decoder fuzz target (fuzz_decoder.cpp), see pendant_add_fuzz_target in ../CMakeLists.txt.
pendant_add_fuzz_target(NAME fuzz_dronecan_decoder SOURCE fuzz_decoder.cpp LIBS pendant::dronecan)
