# pendant::metrics: the run's figures of merit (settling time, IAE, E-hat, ...), pure.
add_library(pendant_metrics src/run_metrics.cpp)
add_library(pendant::metrics ALIAS pendant_metrics)
target_include_directories(pendant_metrics PUBLIC include)
target_link_libraries(pendant_metrics PUBLIC pendant::model pendant::motor PRIVATE pendant::warnings)

pendant_add_gtest(NAME metrics_test SOURCES test/run_metrics_test.cpp test/percentile_test.cpp
                  LINK pendant::metrics pendant::allocation_guard LABELS unit)
