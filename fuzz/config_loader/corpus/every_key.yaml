platform: ma
model:
  link1_m: 0.8
  link2_m: 0.7
  mass_kg: 3.5
  inertia_kgm2: [0.06, 0.065, 0.07]
  gravity_mps2: 9.80665
ingest:
  max_rate_radps: 30
  max_speed_mps: 10
  quaternion_norm_tolerance: 0.02
  attitude_stale_ms: 10
  velocity_stale_ms: 50
  max_future_ms: 2
estimator:
  orientation_noise_rad: 0.01
  velocity_noise_mps: 0.05
  use_angular_rate: true
  nis_gate: 16
  max_consecutive_gated: 5
control:
  lqr: {preset: paper_experiment}
  pdplus: {preset: default, latch_setpoint_on_reset: true}
esc_output:
  command_timeout_ms: 15
  max_source_age_ms: 25
  latch_faults: true
  latch_after_ms: 0
  ground_link_timeout_ms: 0
  failover_window_ms: 4
services:
  controller:
    health_rate_hz: 10
    realtime: {}
