# Pendant stack configuration, as a vehicle runs it: one file for every process, so the model, the
# platform and the noise figures the estimator assumes are the same everywhere. Every key is
# optional; an absent key keeps its default (the paper's values). Unknown keys are errors, reported
# with file, field and value. Simulation relaxes it through simulation.yaml (merged by the launcher).

# Actuation concept: od (8 rotors, 6D wrench), pt (6 rotors, Fx Fy Mz), ma (4 rotors, Fx Fy Mz).
# The --platform flag of each process overrides it.
platform: pt

model:                       # the 5-DoF spherical double pendulum (paper, section V-A)
  link1_m: 0.75
  link2_m: 0.75
  mass_kg: 4.06
  inertia_kgm2: [0.0646, 0.0646, 0.0682]
  gravity_mps2: 9.81

ingest:                      # imu_ingest's validation of the flight controller's samples
  max_rate_radps: 35
  max_speed_mps: 20
  attitude_stale_ms: 20
  velocity_stale_ms: 100

sensors:                     # what the flight controller provides (plant_sim simulates it)
  orientation_rate_hz: 500
  velocity_rate_hz: 100

estimator: {}                # EKF noise and gating (core/estimation/include/pendant/estimation/ekf.hpp)

control:                     # LQR weights and PD+ gains (core/control/include/pendant/control/params.hpp)
  lqr:
    preset: default          # default (paper's simulation Q, R = I) | paper_experiment
  pdplus:
    # The paper's experimental gains (section V-B: Kp = [25, 25, 0.35], Kd = [10, 10, 0.13] for x, y,
    # psi). The simulation gains (preset: default, Kp = diag(400, 400, 100), Kd = 2 sqrt(Kp)) assume
    # no delay: their yaw loop (Kd / Izz ~ 290 rad/s) goes unstable with the few milliseconds of
    # sensor-to-motor latency a real stack has.
    preset: paper_experiment

esc_output:                  # watchdog: zero thrust when commands stop or their source is stale
  # 18, not 20: the zero must be on the bus within 20 ms of the last command (issue 6); esc_output
  # wakes at this deadline, and 2 ms is left for a late wake-up and the CAN send.
  command_timeout_ms: 18
  max_source_age_ms: 20
  latch_faults: false
  # A timeout or stale fault lasting longer than this latches failsafe until an explicit arm
  # (0 = never).
  latch_after_ms: 500

esc_sim: {}                  # the simulated DroneCAN ESCs hosted by plant_sim

plant_sim: {}                # real-time simulation of the platform

services:                    # per process: real-time settings and health report rate
  imu_ingest: {}
  estimator: {}
  controller: {}
  esc_output: {}
  plant_sim: {}
