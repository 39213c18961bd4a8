#!/usr/bin/python3
"""Unit tests of the launcher's pure parts: the stack description and its run options, the
configuration merge and the simulation overlay, timed events, start orders and --bus parsing.
Expected values follow from launch/stack.yaml, deploy/config/*.yaml and the documented rules."""
import argparse
import sys
import tempfile
import time
import unittest
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from pendant_launch import bus, config, scenario, security, stack, supervisor  # noqa: E402

SAMPLE_PATH = ["esc_output", "controller", "estimator", "imu_ingest"]
VALUES = {"platform": "ma", "controller": "pdplus", "dds": "cyclonedds", "bus_iface": "vcan0",
          "plant_iface": "none", "out": "/o", "standby": False, "no_plant": False, "initial": None}


class StackDescription(unittest.TestCase):
    def setUp(self):
        self.desc = stack.load()

    def specs(self, **over):
        return {s.name: s for s in stack.processes(self.desc, dict(VALUES, **over), "/b")}

    def test_processes_in_start_order_with_arguments(self):
        s = self.specs()
        self.assertEqual(list(s), ["esc_output", "controller", "estimator", "imu_ingest",
                                   "plant_sim"])
        self.assertEqual(s["esc_output"].argv, ["/b/esc_output", "--platform", "ma", "--can",
                                                "vcan0"])
        self.assertEqual(s["esc_output"].placement, "bus")
        self.assertEqual(s["controller"].argv[-2:], ["--controller", "pdplus"])
        self.assertEqual(s["plant_sim"].argv[3:], ["--can", "none", "--start-on-arm", "--out",
                                                   "/o"])
        self.assertTrue(s["plant_sim"].ends_run)

    def test_run_options_map_onto_processes(self):
        s = self.specs(standby=True, no_plant=True, out=None)
        self.assertIn("controller_standby", s)
        self.assertEqual(s["controller_standby"].argv[0], "/b/controller")
        self.assertIn("--standby", s["controller_standby"].argv)
        self.assertNotIn("plant_sim", s)
        s = self.specs(initial="0.1,0,0,0,0", out=None)
        self.assertEqual(s["plant_sim"].argv[-2:], ["--initial", "0.1,0,0,0,0"])
        self.assertNotIn("--out", s["plant_sim"].argv)  # unset value: argument and flag go

    def test_recorder_beside_the_stack(self):
        s = self.specs()
        self.assertNotIn("recorder", s)  # no destination (latency, tests): no recorder
        s = self.specs(record="/o/run.mcap", record_stats="/o/run.stats.json")
        self.assertEqual(s["recorder"].argv, ["/b/pendant-record", "--out", "/o/run.mcap",
                                              "--stats", "/o/run.stats.json"])
        self.assertTrue(s["recorder"].beside)
        self.assertFalse(any(p.beside for n, p in s.items() if n != "recorder"))
        s = self.specs(record="/r/recordings/", record_stats=None)
        self.assertEqual(s["recorder"].argv, ["/b/pendant-record", "--out", "/r/recordings/"])
        self.assertEqual(s["recorder"].vendor, "cyclonedds")
        self.assertNotIn("recorder", self.specs(record="/o/run.mcap", record_stats=None,
                                               no_record=True))
        mixed = self.specs(record="/o/run.mcap", record_stats=None, dds="mixed")
        self.assertEqual(mixed["recorder"].vendor, "cyclonedds")

    def test_an_option_is_a_few_lines_of_yaml(self):
        desc = yaml.safe_load(stack.DEFAULT.read_text())
        desc["options"]["fc"] = {"metavar": "sim|px4", "help": "flight controller",
                                 "args": {"imu_ingest": ["--fc", "{fc}"]},
                                 "env": {"all": {"PENDANT_FC": "{fc}"}}}
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "stack.yaml"
            path.write_text(yaml.safe_dump(desc))
            desc = stack.load(path)
        ap = argparse.ArgumentParser()
        stack.add_options(ap, desc)
        values = dict(VALUES, **stack.option_values(ap.parse_args(["--fc", "px4"]), desc))
        s = {p.name: p for p in stack.processes(desc, values, "/b")}
        self.assertEqual(s["imu_ingest"].argv, ["/b/imu_ingest", "--fc", "px4"])
        self.assertEqual(s["controller"].env, {"PENDANT_FC": "px4"})

    def test_secure_reaches_every_process_and_the_operator(self):
        ap = argparse.ArgumentParser()
        stack.add_options(ap, self.desc)
        bare = stack.option_values(ap.parse_args(["--secure"]), self.desc)["secure"]
        self.assertEqual(Path(bare), stack.LAUNCH.parent / "out" / "security")
        self.assertIsNone(stack.option_values(ap.parse_args([]), self.desc)["secure"])
        values = dict(VALUES, secure="/sec")
        for s in stack.processes(self.desc, values, "/b"):
            self.assertEqual(s.env, {"PENDANT_SECURITY_DIR": "/sec"}, s.name)
        self.assertEqual(stack.common_env(self.desc, values), {"PENDANT_SECURITY_DIR": "/sec"})
        self.assertEqual(stack.common_env(self.desc, VALUES), {})

    def test_secure_refuses_mixed_vendors_before_anything_starts(self):
        opts = scenario.RunOptions(out="/o", dds="mixed", options={"secure": "/nonexistent"})
        with self.assertRaisesRegex(ValueError, "--secure with --dds mixed"):
            security.prepare(opts)

    def test_fc_px4_maps_per_value_and_runs_without_a_bus(self):
        ap = argparse.ArgumentParser()
        stack.add_options(ap, self.desc)
        opts = stack.option_values(ap.parse_args(["--fc", "px4", "--fc-dds", "cyclonedds"]),
                                   self.desc)
        s = {p.name: p for p in stack.processes(self.desc, dict(VALUES, **opts), "/b")}
        self.assertEqual(s["imu_ingest"].argv[-2:], ["--fc", "px4"])
        self.assertEqual(s["esc_output"].argv[-2:], ["--output", "px4"])
        self.assertIn("--fc-dds", s["plant_sim"].argv)
        self.assertEqual(stack.bus_of(self.desc, opts, "auto"), "none")
        with self.assertRaisesRegex(ValueError, "--fc px4 runs with --bus none"):
            stack.bus_of(self.desc, opts, "vcan")
        sim = stack.option_values(ap.parse_args([]), self.desc)
        s = {p.name: p for p in stack.processes(self.desc, dict(VALUES, **sim), "/b")}
        self.assertNotIn("--fc", s["imu_ingest"].argv)
        self.assertEqual(stack.bus_of(self.desc, sim, "auto"), "auto")

    def test_esc_nodes_beside_a_bus_plant_sim_does_not_see(self):
        s = self.specs()  # remote_escs unset: plant_sim's own ESC nodes, or no bus
        self.assertNotIn("esc_nodes", s)
        self.assertNotIn("--remote-escs", s["plant_sim"].argv)
        s = self.specs(remote_escs=True)
        self.assertEqual(list(s)[:2], ["esc_output", "esc_nodes"])
        self.assertEqual(s["esc_nodes"].argv, ["/b/esc_nodes", "--platform", "ma", "--can",
                                               "vcan0"])
        self.assertEqual(s["esc_nodes"].placement, "bus")
        self.assertEqual(s["plant_sim"].argv[-1], "--remote-escs")
        ap = argparse.ArgumentParser()
        stack.add_options(ap, self.desc)  # set by the bus: no flag; --no-esc-nodes is one
        flags = {a.option_strings[0] for a in ap._actions if a.option_strings}
        self.assertIn("--no-esc-nodes", flags)
        self.assertNotIn("--remote-escs", flags)

    def test_esc_nodes_run_by_default_where_plant_sim_does_not_see_the_bus(self):
        class Bus:
            def __init__(self, beside):
                self.beside = beside

            def escs_beside_bus(self):
                return self.beside

        self.assertTrue(scenario.remote_escs(Bus(True), {}))
        self.assertFalse(scenario.remote_escs(Bus(True), {"no_esc_nodes": True}))
        self.assertFalse(scenario.remote_escs(Bus(False), {}))  # vcan: plant_sim's own nodes
        guest = bus.resolve("guest", "cyclonedds")
        self.assertIn("tools/esc_nodes", scenario.thrusts_from(guest, {"remote_escs": True}))
        self.assertIn("MotorThrusts", scenario.thrusts_from(guest, {"remote_escs": False}))
        self.assertIn("ActuatorMotors", scenario.thrusts_from(guest, {"fc": "px4"}))

    def test_composed_runs_the_four_services_as_one_process(self):
        import shlex
        s = self.specs(composed=True, standby=True, fc="px4")
        self.assertEqual(list(s), ["composed", "controller_standby", "plant_sim"])
        c = s["composed"]
        self.assertEqual(c.argv[0], "/b/pendant-composed")
        nodes = [shlex.split(c.argv[i + 1]) for i, a in enumerate(c.argv) if a == "--node"]
        self.assertEqual(nodes, [  # each service's own arguments, options' included, in order
            ["esc_output", "--platform", "ma", "--can", "vcan0", "--output", "px4"],
            ["controller", "--platform", "ma", "--controller", "pdplus"],
            ["estimator"], ["imu_ingest", "--fc", "px4"]])
        self.assertEqual(c.services, ["esc_output", "controller", "estimator", "imu_ingest"])
        self.assertEqual((c.vendor, c.placement), ("cyclonedds", "bus"))
        self.assertEqual(self.specs(composed=True, dds="fastdds")["composed"].vendor, "fastdds")
        with self.assertRaisesRegex(ValueError, "--composed: --dds mixed puts esc_output on "
                                                "fastdds, controller on cyclonedds"):
            self.specs(composed=True, dds="mixed")
        with self.assertRaisesRegex(ValueError, "--bus guest: --composed"):
            stack.bus_of(self.desc, {"composed": True}, "guest")
        self.assertEqual(stack.bus_of(self.desc, {"composed": True}, "none"), "none")
        self.assertIn(stack.bus_of(self.desc, {"composed": True}, "auto"), ("vcan", "none"))

    def test_chain_is_a_bare_flag_of_the_composed_process_only(self):
        p = argparse.ArgumentParser()
        stack.add_options(p, self.desc)
        values = stack.option_values(p.parse_args(["--composed", "--chain"]), self.desc)
        self.assertIs(values["chain"], True)
        c = self.specs(**values)["composed"]
        self.assertEqual(c.argv[1], "--chain")  # before the first --node: pendant-composed's own
        self.assertNotIn("--chain", self.specs(composed=True)["composed"].argv)
        with self.assertRaisesRegex(ValueError, "--chain needs --composed"):
            self.specs(chain=True)

    def test_mixed_vendor_map(self):
        s = self.specs(dds="mixed")
        self.assertEqual({n: p.vendor for n, p in s.items()},
                         {"esc_output": "fastdds", "controller": "cyclonedds",
                          "estimator": "fastdds", "imu_ingest": "cyclonedds",
                          "plant_sim": "cyclonedds"})
        with self.assertRaisesRegex(ValueError, "--dds: 'opendds'"):
            stack.vendor_of(self.desc, "opendds", "controller")

    def test_bad_description_names_file_and_field(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "stack.yaml"
            path.write_text("processes:\n  esc_output:\n    argz: []\n")
            with self.assertRaisesRegex(ValueError, r"stack.yaml: processes.esc_output: .*argz"):
                stack.load(path)


class Configuration(unittest.TestCase):
    def test_vehicle_latches_and_the_simulation_overlay_relaxes_only_that(self):
        vehicle = yaml.safe_load(config.VEHICLE.read_text())
        self.assertEqual(vehicle["esc_output"]["latch_after_ms"], 500)
        overlay = yaml.safe_load(config.SIMULATION.read_text())
        # latch off; the simulated ESC nodes' Status rate (esc_sim: the simulation's own section);
        # the default scheduler for the four services (test_realtime_keeps_the_vehicle_profile);
        # SCHED_FIFO for the simulated ESC nodes, which only the simulation runs
        off = {"realtime": {"lock_memory": False, "fifo_priority": 0}}
        nodes = {"realtime": {"lock_memory": False, "fifo_priority": 60}}
        self.assertNotIn("esc_nodes", vehicle["services"])
        self.assertEqual(overlay, {"esc_output": {"latch_after_ms": 0},
                                   "esc_sim": {"status_rate_hz": 10},
                                   "services": {**{s: off for s in SAMPLE_PATH},
                                                "esc_nodes": nodes}})
        with tempfile.TemporaryDirectory() as tmp:
            merged = yaml.safe_load(config.write(tmp, settings={"sensors": {
                "orientation_rate_hz": 1000}}).read_text())
        want = config.merge(vehicle, overlay)
        want["sensors"]["orientation_rate_hz"] = 1000
        self.assertEqual(merged, want)
        self.assertEqual(merged["esc_output"]["command_timeout_ms"],
                         vehicle["esc_output"]["command_timeout_ms"])

    def test_realtime_keeps_the_vehicle_profile(self):
        vehicle = yaml.safe_load(config.VEHICLE.read_text())
        # The vehicle: every service of the sample path SCHED_FIFO with its memory locked, the
        # priorities falling from esc_output towards the sensor end (the systemd units' order).
        prio = [vehicle["services"][s]["realtime"]["fifo_priority"] for s in SAMPLE_PATH]
        self.assertEqual(prio, sorted(prio, reverse=True))
        self.assertTrue(all(1 <= p <= 99 for p in prio))
        self.assertTrue(all(vehicle["services"][s]["realtime"]["lock_memory"] for s in SAMPLE_PATH))
        with tempfile.TemporaryDirectory() as tmp:
            sim = yaml.safe_load(config.write(tmp, name="sim.yaml").read_text())
            rt = yaml.safe_load(config.write(tmp, name="rt.yaml", keep=("services",)).read_text())
        for s in SAMPLE_PATH:
            self.assertEqual(sim["services"][s]["realtime"]["fifo_priority"], 0)
            self.assertEqual(rt["services"][s], vehicle["services"][s])
        # --realtime keeps only the vehicle's services: the rest of the overlay still applies, and
        # a process the vehicle does not run keeps the overlay's entry.
        self.assertEqual(rt["esc_output"]["latch_after_ms"], 0)
        self.assertEqual(rt["services"]["esc_nodes"], sim["services"]["esc_nodes"])
        self.assertIn("realtime", stack.load()["options"])

    def test_merge_is_key_by_key(self):
        self.assertEqual(config.merge({"a": {"b": 1, "c": 2}, "d": [1]}, {"a": {"c": 3}, "d": [2]}),
                         {"a": {"b": 1, "c": 3}, "d": [2]})


class Scenario(unittest.TestCase):
    def test_events_sorted_with_the_swap(self):
        o = scenario.RunOptions(out="", duration=5, swap_at=1.5, events=["3:disarm",
                                                                          "1:stop=controller"])
        self.assertEqual(scenario.parse_events(o), [(1.0, "stop=controller"),
                                                    (1.5, "controller=pdplus"), (3.0, "disarm")])
        for bad in ("6:arm", "x:arm", "1:arm=now", "1:explode=controller", "1:controller"):
            with self.assertRaisesRegex(ValueError, "--event"):
                scenario.parse_events(scenario.RunOptions(out="", duration=5, events=[bad]))

    def test_start_orders(self):
        procs = [argparse.Namespace(name=n) for n in ("a", "b", "c")]
        names = lambda order: [p.name for p in order]  # noqa: E731
        self.assertEqual(names(scenario.start_order("reverse", procs)), ["c", "b", "a"])
        self.assertEqual(names(scenario.start_order("b,c,a", procs)), ["b", "c", "a"])
        self.assertEqual(sorted(names(scenario.start_order("random", procs, 3))), ["a", "b", "c"])
        with self.assertRaisesRegex(ValueError, "--start-order"):
            scenario.start_order("a,b", procs)


class Supervisor(unittest.TestCase):
    """Restart=on-failure as systemd: a failed process restarts after the back-off, a clean exit
    and a stop by the supervisor are final, a process that ignores SIGTERM is killed."""

    def test_restart_on_failure_only(self):
        with tempfile.TemporaryDirectory() as tmp:
            flag = {"stop": False}
            failing = supervisor.Process("failing", ["sh", "-c", "exit 3"], {}, tmp)
            clean = supervisor.Process("clean", ["true"], {}, tmp)
            final = supervisor.Process("final", ["sh", "-c", "exit 4"], {}, tmp, restart=False)
            for p in (failing, clean, final):
                p.start(flag)
            self.assertTrue(supervisor.supervise_until([failing, clean], time.monotonic() + 1.4,
                                                       flag))
            self.assertFalse(supervisor.supervise_until([final], time.monotonic() + 5, flag))
            self.assertGreaterEqual(failing.restarts, 1)  # 0.5 s back-off: one or two restarts
            self.assertLessEqual(failing.restarts, 3)
            self.assertEqual(clean.restarts, 0)
            self.assertEqual(clean.poll(), 0)
            self.assertIn("exit 3", (Path(tmp) / "failing.log").read_text())

    def test_stop_kills_what_ignores_sigterm(self):
        with tempfile.TemporaryDirectory() as tmp:
            p = supervisor.Process("stubborn", ["sh", "-c", "trap '' TERM; sleep 30"], {}, tmp,
                                   stop_timeout=0.5)
            p.start()
            time.sleep(0.2)
            t0 = time.monotonic()
            p.stop()
            self.assertFalse(p.running())
            self.assertLess(time.monotonic() - t0, 5.0)
            self.assertEqual(p.poll(), -9)  # a stop by the supervisor is final: no restart
            self.assertEqual(p.restarts, 0)


class BusOption(unittest.TestCase):
    def test_explicit_providers(self):
        self.assertEqual(bus.resolve("none").iface, "none")
        p = bus.resolve("can:can1")
        self.assertEqual((p.name, p.iface, p.plant_iface()), ("can:can1", "can1", "can1"))
        self.assertEqual(bus.resolve("vcan").iface, "vcan0")
        for spec in ("none", "vcan", "can:can1"):  # no bus, or one plant_sim's ESC nodes are on
            self.assertFalse(bus.resolve(spec).escs_beside_bus(), spec)

        class Elsewhere(bus.Provider):  # frames plant_sim does not see
            has_can, iface = True, "vcan0"

            def plant_iface(self):
                return "none"
        self.assertTrue(Elsewhere().escs_beside_bus())
        for bad in ("can:", "uml", "dds"):
            with self.assertRaisesRegex(ValueError, "--bus"):
                bus.resolve(bad)


if __name__ == "__main__":
    unittest.main()
