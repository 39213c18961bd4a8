esc_output: {command_timeout_ms: "20", latch_faults: yes, max_source_age_ms: 0x14}
ingest: {attitude_stale_ms: 1e-30}
