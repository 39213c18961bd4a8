model:
  mass_kg: .nan
  inertia_kgm2: [1, 2]
esc_output:
  command_timeout_ms: -1
  failover_window_ms: 1e308
