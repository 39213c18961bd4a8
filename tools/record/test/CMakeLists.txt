pendant_add_gtest(NAME recording_test SOURCES recording_test.cpp LINK pendant_record_core LABELS unit)
