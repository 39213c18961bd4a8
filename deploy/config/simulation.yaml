# The simulation overlay: what the simulated stack relaxes of the vehicle configuration
# (pendant.yaml). The launcher merges it over pendant.yaml for `pendant sim`, `up` and `latency`
# and the stack tests (key by key; a key absent here keeps the vehicle's value); a vehicle never
# reads it. `--vehicle` runs the vehicle configuration as it is.
esc_output:
  # A simulated run shares a development host with other work (and, on the guest bus, esc_output
  # shares the guest's one CPU with the bus): a stall longer than the vehicle's latch_after_ms
  # would latch failsafe and end the run at zero thrust. 0: never latch; the watchdog still zeroes.
  latch_after_ms: 0
