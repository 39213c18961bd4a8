# The Pendant stack as the launcher runs it (pendant_launch/stack.py reads this file): which
# processes, with which arguments, on which DDS vendor, where. On a companion computer the units in
# deploy/systemd run the same processes.
#
# Arguments are templates: {platform} {controller} {bus_iface} {plant_iface} {out} and every run
# option below by its name. An argument whose value is unset is left out with the --flag before it.
processes:                 # in start order: consumers first, so the first samples find a reader
  recorder:                # pendant-record: every topic into MCAP (tools/record)
    exe: pendant-record
    args: [--out, "{record}", --stats, "{record_stats}"]
    enabled_by: record     # sim and up set a default (OUT/run.mcap, RUN_DIR/recordings/)
    disabled_by: no_record
    beside: true           # it only reads: started before the rest, stopped after them, not
                           # in the ready wait or --start-order, never restarted in a timed run
  esc_output:
    args: [--platform, "{platform}", --can, "{bus_iface}"]
    placement: bus         # beside the bus (a bus provider may run it elsewhere: bus/guest)
  controller:
    args: [--platform, "{platform}", --controller, "{controller}"]
  controller_standby:      # hot standby: the same law on command channel 1 (core/actuation)
    exe: controller
    args: [--platform, "{platform}", --controller, "{controller}", --standby,
           --name, controller_standby]
    enabled_by: standby
  estimator: {}
  imu_ingest: {}
  plant_sim:
    args: [--platform, "{platform}", --can, "{plant_iface}", --start-on-arm, --out, "{out}"]
    disabled_by: no_plant
    ends_run: true         # a timed run fails when it exits; it is not restarted there

vendors:                   # --dds NAME puts every process on NAME, except for these maps
  mixed: {default: cyclonedds, estimator: fastdds, esc_output: fastdds}

# Run options: each becomes a flag of `pendant sim`, `up` and `latency` (pendant_launch/README.md).
# A flag without `args`/`env` is a switch that processes name in enabled_by / disabled_by.
options:
  record:
    metavar: FILE|DIR/
    help: "where pendant-record writes (sim: OUT/run.mcap; up: RUN_DIR/recordings/, one file per start)"
    args: {recorder: []}   # the recorder's --out names it
  no_record:
    help: no pendant-record beside the stack
  standby:
    help: also run a hot-standby controller (controller_standby)
  no_plant:
    help: "services only, no plant_sim (a real platform)"
  initial:
    metavar: Q1,...,Q5
    help: "initial joint angles in rad (default: the paper's)"
    args: {plant_sim: [--initial, "{initial}"]}
