# fuzz: every child folder with a CMakeLists.txt is a module.
pendant_add_children()

# In the fuzz preset, give libFuzzer coverage of the libraries under test, not only of the target's
# own file: instrument them with -fsanitize=fuzzer-no-link (targets are global, so this works from
# here; nothing changes in the other presets).
if(PENDANT_FUZZ)
  foreach(lib pendant_dronecan pendant_config pendant_model_config pendant_control_config
              pendant_estimation_config pendant_sensors_config pendant_ingest_config
              pendant_actuation_config)
    if(TARGET ${lib})
      set_property(TARGET ${lib} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
    endif()
  endforeach()
endif()
