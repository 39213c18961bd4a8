# The simulation overlay: what the simulated stack relaxes of the vehicle configuration
# (pendant.yaml). The launcher merges it over pendant.yaml for `pendant sim`, `up` and `latency`
# and the stack tests (key by key; a key absent here keeps the vehicle's value); a vehicle never
# reads it. `--vehicle` runs the vehicle configuration as it is.
esc_output:
  # A simulated run shares a development host with other work (and, on the guest bus, esc_output
  # shares the guest's one CPU with the bus): a stall longer than the vehicle's latch_after_ms
  # would latch failsafe and end the run at zero thrust. 0: never latch; the watchdog still zeroes.
  latch_after_ms: 0
esc_sim:
  # The simulated ESC nodes' esc.Status rate (real ESCs send at their firmware's rate). At 50 Hz six
  # nodes put about 900 frames/s on the bus; where the nodes share one slow CPU with esc_output
  # (bench/guest_esc_nodes) that starves esc_output of commands. 10 Hz still refreshes esc_output's
  # ESC telemetry five times within its reporting timeout (esc_status_timeout_ms, 500 ms).
  status_rate_hz: 10
services:
  # The default scheduler: a simulated stack shares a development host (and its two cores) with the
  # developer's work, plant_sim and, on the guest bus, a virtual machine; SCHED_FIFO processes would
  # starve them. `--realtime` keeps the vehicle's entries here: its real-time profile as it is.
  imu_ingest: {realtime: {lock_memory: false, fifo_priority: 0}}
  estimator: {realtime: {lock_memory: false, fifo_priority: 0}}
  controller: {realtime: {lock_memory: false, fifo_priority: 0}}
  esc_output: {realtime: {lock_memory: false, fifo_priority: 0}}
  # The simulated ESC nodes (tools/esc_nodes, only beside a bus plant_sim does not see: the guest's)
  # stand for hardware, which never waits for a CPU. In the guest they share its one CPU with
  # esc_output; at the default scheduler their reports to plant_sim stalled for tens of ms, and past
  # the nodes' watchdog plant_sim spins the rotors down (bench/guest_esc_nodes). They block on the
  # bus between frames (at most 5 ms), so SCHED_FIFO cannot starve esc_output.
  esc_nodes: {realtime: {lock_memory: false, fifo_priority: 60}}
