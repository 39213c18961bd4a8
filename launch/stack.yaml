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
  composed:                # --composed: the services it lists as threads of this one process
    exe: pendant-composed  # (services/composed), in their place: each listed process' arguments
    composes: [esc_output, controller, estimator, imu_ingest]   # become one --node "NAME ARGS"
    enabled_by: composed
  esc_output:
    args: [--platform, "{platform}", --can, "{bus_iface}"]
    placement: bus         # beside the bus (a bus provider may run it elsewhere: bus/guest)
  esc_nodes:               # the simulated ESC nodes (tools/esc_nodes) on a bus plant_sim does not
    args: [--platform, "{platform}", --can, "{bus_iface}"]   # see: they answer esc_output there
    placement: bus
    enabled_by: remote_escs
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
  realtime:                # read by scenario.Stack: the overlay's `services` section is left out
    help: "the vehicle's real-time profile (services.*.realtime of the vehicle config: SCHED_FIFO,
      memory locked) instead of the simulation overlay's default scheduler"
  no_plant:
    help: "services only, no plant_sim (a real platform)"
  initial:
    metavar: Q1,...,Q5
    help: "initial joint angles in rad (default: the paper's)"
    args: {plant_sim: [--initial, "{initial}"]}
  secure:
    metavar: DIR
    const: out/security    # a bare --secure (relative to the repository)
    help: "DDS Security for every process and the operator's pendantctl, with the folder DIR
      (default out/security, made by deploy/security/pendant-security when missing); one vendor"
    env: {all: {PENDANT_SECURITY_DIR: "{secure}"}}
  fc:                      # issue 18: a simulated PX4 on uXRCE-DDS (deploy/px4/README.md)
    choices: [sim, px4]
    default: sim
    metavar: sim|px4
    help: "the flight controller: sim (plant_sim's sensor topics, DroneCAN ESCs) or px4 (PX4's
      uXRCE-DDS topics in, offboard ActuatorMotors out; no CAN bus)"
    values:
      px4:
        bus: none
        args: {imu_ingest: [--fc, px4], esc_output: [--output, px4], plant_sim: [--fc, px4]}
  fc_dds:
    metavar: fastdds|cyclonedds
    help: "--fc px4: the DDS vendor of the simulated PX4's side (default fastdds, as the agent)"
    args: {plant_sim: [--fc-dds, "{fc_dds}"]}
  px4_clock_offset_s:
    metavar: S
    help: "--fc px4: the simulated PX4's clock minus CLOCK_REALTIME, s"
    args: {plant_sim: [--px4-clock-offset-s, "{px4_clock_offset_s}"]}
  px4_clock_drift_ppm:
    metavar: PPM
    help: "--fc px4: the simulated PX4's clock rate minus CLOCK_MONOTONIC's, ppm"
    args: {plant_sim: [--px4-clock-drift-ppm, "{px4_clock_drift_ppm}"]}
  px4_clock_steps:
    metavar: "T,S[;T,S...]"
    help: "--fc px4: the simulated PX4's clock jumps by S s at T s of the run (';' between steps)"
    args: {plant_sim: [--px4-clock-step, "{px4_clock_steps}"]}
  remote_escs:             # set by the bus, no flag: true where the ESC nodes run beside the bus
    set_by: bus
    help: "plant_sim applies the thrusts the ESC nodes beside the bus decoded from the frames"
    args: {plant_sim: [--remote-escs]}
  composed:
    help: "imu_ingest, estimator, controller and esc_output as threads of one pendant-composed
      process (services/composed/README.md): one DDS vendor, esc_output on this host (no guest
      bus; auto: vcan, else none)"
    native_bus: true       # the bus provider may not move esc_output elsewhere
  chain:
    help: "--composed: each stage of the sample path runs also on the thread of the stage before
      it, right after its writes (no thread hand-off from imu_ingest to esc_output;
      services/composed/README.md)"
    flag: true             # a bare flag that adds these arguments
    requires: composed
    args: {composed: [--chain]}
  no_esc_nodes:             # the ESC nodes run beside a bus plant_sim does not see by default
    help: "plant_sim applies esc_output's thrust reports instead of the thrusts the simulated ESC
      nodes beside a bus plant_sim does not see (the guest bus) decoded from the frames
      (bench/guest_esc_nodes compares both)"
