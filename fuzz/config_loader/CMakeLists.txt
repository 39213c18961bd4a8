# Configuration-loader fuzz target (fuzz_config.cpp), see pendant_add_fuzz_target in ../CMakeLists.txt.
# -max_len keeps inputs config-sized (a few KiB); deeper inputs only test yaml-cpp's recursion.
pendant_add_fuzz_target(NAME fuzz_config_loader SOURCE fuzz_config.cpp
  LIBS pendant::config pendant::model_config pendant::control_config pendant::estimation_config
       pendant::sensors_config pendant::ingest_config pendant::actuation_config pendant::rt
  FUZZER_ARGS -max_len=4096)
