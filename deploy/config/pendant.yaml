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
  # Presets (core/control/README.md, "Presets", has each one's measured delay margin):
  #   paper_simulation (= default) | paper_experiment | delay_robust.
  # delay_robust is designed for the stack's latency: stable and damped for any sensor-to-motor
  # delay up to esc_output's max_source_age_ms (20 ms), with and without the ESCs' 30 ms rotor lag
  # (core/control delay_design.hpp). The paper's simulation PD+ gains assume no delay (their yaw
  # loop goes unstable with a few ms); its experimental gains leave the second pendulum mode
  # (4.86 Hz) nearly undamped. A preset is chosen per law and may be overridden per platform
  # (od | pt | ma), e.g. `pdplus: {preset: delay_robust, pt: {preset: paper_experiment}}`.
  lqr:
    preset: delay_robust
  pdplus:
    preset: delay_robust

esc_output:                  # watchdog: zero thrust when commands stop or their source is stale
  # 18, not 20: the zero must be on the bus within 20 ms of the last command (issue 6); esc_output
  # wakes at this deadline, and 2 ms is left for a late wake-up and the CAN send.
  command_timeout_ms: 18
  max_source_age_ms: 20
  latch_faults: false
  # A timeout or stale fault lasting longer than this latches failsafe until an explicit arm
  # (0 = never).
  latch_after_ms: 500
  # Armed with no operator heartbeat (pendantctl session / heartbeat) for this long -> disarm, as
  # the operator's disarm would. 0 = never: a lost ground link changes nothing on the vehicle (the
  # suspended platform is safe either way; a vehicle whose operator must hold the link sets it).
  ground_link_timeout_ms: 0

esc_sim: {}                  # the simulated DroneCAN ESCs hosted by plant_sim

plant_sim: {}                # real-time simulation of the platform

services:                    # per process: real-time settings and health report rate
  # The real-time profile (runtime/rt/include/pendant/rt/realtime.hpp): the four services of the
  # sample path lock their memory and run SCHED_FIFO, set before the DDS participant exists so the
  # vendors' receive and delivery threads inherit it. Priorities fall along the chain towards the
  # sensor end (esc_output, the watchdog on the last hop, highest), as the systemd units say.
  # Without CAP_SYS_NICE / CAP_IPC_LOCK a service warns on stderr ("warning: real-time setup: ...")
  # and runs on the default scheduler (required: false). A vehicle with a core to spare pins the
  # chain to it (`cpu_affinity: [1]`). The simulation overlay turns the profile off;
  # `pendant sim|up|latency --realtime` keeps it.
  imu_ingest: {realtime: {lock_memory: true, fifo_priority: 70}}
  estimator: {realtime: {lock_memory: true, fifo_priority: 75}}
  controller: {realtime: {lock_memory: true, fifo_priority: 80}}
  esc_output: {realtime: {lock_memory: true, fifo_priority: 85}}
  plant_sim: {}
