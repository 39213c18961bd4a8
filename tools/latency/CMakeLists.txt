# tools/latency: the analysis behind deploy/latency (Python, Debian's /usr/bin/python3).
pendant_add_test(NAME latency_analyze_test
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/analyze_test.py
                 LABELS unit TIMEOUT 60)
# The one latency run in ctest: 3 s DDS-only natively (about 15 s wall).
pendant_add_test(NAME latency_smoke_test
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.py
                         ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/out/latency_smoke
                 LABELS dds integration TIMEOUT 90)
