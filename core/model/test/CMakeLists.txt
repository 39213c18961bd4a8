pendant_add_gtest(NAME model_pendulum_test SOURCES pendulum_test.cpp LINK pendant::model LABELS unit)
pendant_add_gtest(NAME model_config_test SOURCES model_config_test.cpp LINK pendant::model_config LABELS unit)
pendant_add_gtest(NAME model_dual_test SOURCES dual_test.cpp LINK pendant::model LABELS unit)
