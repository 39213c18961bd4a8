# tools/results: bench/results/*.json -> docs/results.md (Python, Debian's /usr/bin/python3).
pendant_add_test(NAME results_render_test
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/render_test.py
                 LABELS unit TIMEOUT 30)
