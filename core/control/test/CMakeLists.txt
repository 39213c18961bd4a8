pendant_add_gtest(NAME control_lqr_test SOURCES lqr_test.cpp LINK pendant::control LABELS unit)
pendant_add_gtest(NAME control_pdplus_test SOURCES pdplus_test.cpp
                  LINK pendant::control pendant::allocation_guard LABELS unit)
pendant_add_gtest(NAME control_config_test SOURCES control_config_test.cpp LINK pendant::control_config LABELS unit)
pendant_add_gtest(NAME control_delay_test SOURCES delay_test.cpp LINK pendant::control LABELS unit)
pendant_add_gtest(NAME control_delay_design_test SOURCES delay_design_test.cpp LINK pendant::control LABELS unit)
