#!/usr/bin/env python3
"""Malformed configuration cases (issue 7, "Bad input", configs).

Each case takes one real file of the repository (a node YAML, a graph, the URDF, the robot
YAML, the QoS XML or a scenario), breaks it in one place (a textual edit that must match the
real file exactly once, so that a changed source file fails the case instead of silently
testing nothing), writes the result into a temporary directory and runs the real executable
on it. A case passes when the program
  - exits non-zero (1 for a bad config; never by a signal or a timeout),
  - prints no READY line (nothing started, nothing moved),
  - names the broken file, the line of the edit (where a line exists) and the key.

  config_cases.py --list                 the case names
  config_cases.py --build-dir B CASE...  runs the cases (exit 1 if one fails)
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
TIMEOUT_S = 60


class Case:
    def __init__(self, name, source, edit, command, key, line=True, target_name=None,
                 expect_code=1, line_of=None):
        """source: the real file (relative to the root); edit: (old, new) text, or None for a
        file that does not exist; command: argv with {file} for the broken file, {tmp} for
        the temp dir, {bin} for the build's bin dir, {root} the repository; key: a text the
        message must contain; line: True (the line of the edit), an int, or None; line_of: a
        text of the broken file whose line is expected instead (the enclosing element)."""
        self.name, self.source, self.edit, self.command = name, source, edit, command
        self.key, self.line, self.expect_code, self.line_of = key, line, expect_code, line_of
        self.target_name = target_name or os.path.basename(source)


def node(executable, flag="--config"):
    return ["{bin}/" + executable, flag, "{file}"]


COMPOSE_UP = ["{root}/deploy/compose", "up", "--graph", "{file}", "--runs-dir", "{tmp}/runs"]
COMPOSE_RUN = ["{root}/deploy/compose", "run", "--scenario", "{file}", "--out", "{tmp}/out",
               "--runs-dir", "{tmp}/runs", "--no-plots"]

CASES = [
    # --- node YAMLs (components/config Reader) ---
    Case("hal_unknown_key", "config/hal.yaml", ("  max_force: 6000.0", "  max_forse: 6000.0"),
         node("lola_hal"), "sensors.max_forse: unknown key"),
    Case("hal_wrong_type", "config/hal.yaml", ("tick_s: 0.001 ", "tick_s: fast "),
         node("lola_hal"), "tick_s: expected a number"),
    Case("hal_out_of_range", "config/hal.yaml",
         ("max_age_ticks: 20 ", "max_age_ticks: -5 "), node("lola_hal"),
         "commands.check.max_age_ticks"),
    Case("hal_nan", "config/hal.yaml", ("quaternion_tolerance: 0.01 ", "quaternion_tolerance: .nan "),
         node("lola_hal"), "sensors.quaternion_tolerance"),
    Case("planner_mapping_for_number", "config/planner.yaml",
         ("step_time_s: 0.8 ", "step_time_s: {a: 1} "), node("lola_planner"),
         "planner.timing.step_time_s: expected a number"),
    Case("planner_missing_file", "config/planner.yaml", None, node("lola_planner"),
         "cannot open", line=None, target_name="no_such_planner.yaml"),
    Case("observer_bad_yaml", "config/observer.yaml",
         ("    foot_mass: 1.6                # m_f per foot", "    foot_mass: [1.6               # m_f per foot"),
         node("lola_observer"), "", line=None),
    Case("mpc_bad_choice", "config/mpc_stabilizer.yaml", ("mode: mpc ", "mode: predictive "),
         node("lola_mpc_stabilizer"), "mode: 'predictive'"),
    Case("mpc_out_of_range", "config/mpc_stabilizer.yaml", ("horizon_s: 0.8 ", "horizon_s: 80 "),
         node("lola_mpc_stabilizer"), "horizon_s"),
    Case("lsik_unknown_posture", "config/local_stabilizer_ik.yaml",
         ("comfort_posture: nominal ", "comfort_posture: slouching "),
         node("lola_local_stabilizer_ik"), "comfort_posture"),
    Case("lsik_bool_wrong_type", "config/local_stabilizer_ik.yaml",
         ("local_stabilization: true ", "local_stabilization: maybe "),
         node("lola_local_stabilizer_ik"), "local_stabilization: expected true or false"),
    Case("sim_bad_terrain", "config/lola_sim.yaml", ("type: flat ", "type: lava "),
         node("lola_sim"), "physics.terrain.type"),
    Case("sim_list_for_number", "config/lola_sim.yaml", ("gravity: 9.81 ", "gravity: [0, 0, -9.81] "),
         node("lola_sim"), "physics.gravity"),
    Case("bridge_bad_endpoint", "config/hardware_bridge.yaml",
         ("listen: 127.0.0.1:47801 ", "listen: 127.0.0.1:notaport "),
         node("lola_hardware_bridge"), "listen"),
    Case("bus_probe_bad_role", "config/bus_probe.yaml", ("role: ping ", "role: pang "),
         node("lola_bus_probe"), "role"),
    # --- the robot: URDF and its YAML (lola_model, as every node loads them) ---
    Case("urdf_truncated", "config/robot/lola.urdf", ('<joint name="l_hip_roll" type="revolute">', '<joint name="l_hip_roll" type="revolute"'),
         ["{bin}/lola_hal", "--urdf", "{file}"], "", line=None),
    Case("urdf_bad_number", "config/robot/lola.urdf",
         ('<limit lower="-0.35" upper="0.6" effort="250" velocity="6"/>',
          '<limit lower="-0.35" upper="zero" effort="250" velocity="6"/>'),
         ["{bin}/lola_sim", "--urdf", "{file}"], "upper",
         line_of='<joint name="l_hip_roll" type="revolute">'),
    Case("urdf_unknown_parent", "config/robot/lola.urdf",
         ('<parent link="l_hip_yaw_link"/>', '<parent link="l_hip_yaw_lnk"/>'),
         ["{bin}/lola_model", "--urdf", "{file}"], "l_hip_yaw_lnk",
         line_of='<joint name="l_hip_roll" type="revolute">'),
    Case("urdf_missing_file", "config/robot/lola.urdf", None,
         ["{bin}/lola_planner", "--urdf", "{file}"], "cannot open", line=None,
         target_name="no_such_robot.urdf"),
    Case("robot_yaml_unknown_joint", "config/robot/lola.yaml",
         ("  - l_knee            # 3", "  - l_kneee           # 3"),
         ["{bin}/lola_observer", "--robot", "{file}"], "l_kneee"),
    # --- the QoS XML (components/bus) ---
    Case("qos_bad_xml", "config/qos/lola_qos.xml",
         ('<data_writer profile_name="lola.stream">', '<data_writer profile_name="lola.stream"'),
         ["{bin}/lola_hal", "--qos", "{file}"], ""),
    Case("qos_unknown_element", "config/qos/lola_qos.xml",
         ("        <publishMode><kind>SYNCHRONOUS</kind></publishMode>\n        <data_sharing><kind>OFF</kind></data_sharing>\n      </qos>\n      <times>\n        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>\n      </times>\n    </data_writer>\n    <!-- Lockstep / recording reader",
          "        <publishMod><kind>SYNCHRONOUS</kind></publishMod>\n        <data_sharing><kind>OFF</kind></data_sharing>\n      </qos>\n      <times>\n        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>\n      </times>\n    </data_writer>\n    <!-- Lockstep / recording reader"),
         ["{bin}/lola_local_stabilizer_ik", "--qos", "{file}"], "publishMod"),
    Case("qos_bad_enum", "config/qos/lola_qos.xml",
         ('<data_writer profile_name="lola.health">\n      <topic>\n        <historyQos><kind>KEEP_LAST</kind>',
          '<data_writer profile_name="lola.health">\n      <topic>\n        <historyQos><kind>KEEP_MOST</kind>'),
         ["{bin}/lola_planner", "--qos", "{file}"], "kind"),
    Case("qos_missing_profile", "config/qos/lola_qos.xml",
         ('<data_writer profile_name="lola.command">', '<data_writer profile_name="lola.commands">'),
         ["{bin}/lola_planner", "--qos", "{file}"], "no data_writer profile 'lola.command'",
         line_of="<profiles>"),
    Case("qos_missing_file", "config/qos/lola_qos.xml", None,
         ["{bin}/lola_mpc_stabilizer", "--qos", "{file}"], "cannot open", line=None,
         target_name="no_such_qos.xml"),
    # --- the graph YAML (deploy/launcher/graph.py) ---
    Case("graph_missing_key", "deploy/graphs/sim.yaml",
         ("    executable: lola_hal\n", "    exe: lola_hal\n"), COMPOSE_UP,
         "components.hal: missing required key 'executable'"),
    Case("graph_wrong_type", "deploy/graphs/sim.yaml",
         ("  hal:\n    executable: lola_hal\n    args: [--config, \"${root}/config/hal.yaml\", \"${mode}\", \"--rt-priority=${rt_priority}\"]\n    depends_on: [sim]\n    ready: {line: READY, timeout_s: 30}",
          "  hal:\n    executable: lola_hal\n    args: [--config, \"${root}/config/hal.yaml\", \"${mode}\", \"--rt-priority=${rt_priority}\"]\n    depends_on: [sim]\n    ready: {line: READY, timeout_s: half a minute}"),
         COMPOSE_UP, "components.hal.ready.timeout_s"),
    Case("graph_bad_policy", "deploy/graphs/sim.yaml",
         ("    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}\n    required: true\n  planner:",
          "    restart: {policy: sometimes, backoff_s: 0.1, max_retries: 3}\n    required: true\n  planner:"),
         COMPOSE_UP, "restart.policy: 'sometimes'"),
    Case("graph_unknown_dependency", "deploy/graphs/sim.yaml",
         ("    depends_on: [sim]\n    ready: {line: READY, timeout_s: 30}\n    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}\n    required: true\n  planner:",
          "    depends_on: [simulator]\n    ready: {line: READY, timeout_s: 30}\n    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}\n    required: true\n  planner:"),
         COMPOSE_UP, "unknown component 'simulator'"),
    Case("graph_bad_yaml", "deploy/graphs/sim.yaml", ("  sim:\n", "  sim: [\n"), COMPOSE_UP,
         "YAML syntax error"),
    Case("graph_missing_file", "deploy/graphs/sim.yaml", None, COMPOSE_UP, "cannot read",
         line=None, target_name="no_such_graph.yaml"),
    # --- scenario files (lola_scenario --check through compose run) ---
    Case("scenario_missing_key", "config/scenarios/step_in_place.yaml",
         ("duration_s: 20.0\n", ""), COMPOSE_RUN, "duration_s: required key is missing", line=None),
    Case("scenario_out_of_range", "config/scenarios/step_in_place.yaml",
         ("duration_s: 20.0", "duration_s: -3"), COMPOSE_RUN, "duration_s"),
    Case("scenario_unknown_key", "config/scenarios/step_in_place.yaml",
         ("seed: 1\n", "seed: 1\nsed: 2\n"), COMPOSE_RUN, "sed: unknown key"),
    Case("scenario_bad_mode", "config/scenarios/step_in_place.yaml",
         ("stabilizer: {mode: off}", "stabilizer: {mode: offf}"), COMPOSE_RUN, "stabilizer.mode"),
    Case("scenario_wrong_type", "config/scenarios/push_in_place.yaml",
         ("seed: 1", "seed: one"), COMPOSE_RUN, "seed"),
    Case("scenario_set_bad_value", "config/scenarios/step_in_place.yaml", ("seed: 1", "seed: 1"),
         COMPOSE_RUN + ["--set", "duration_s=forever"], "(--set duration_s=forever): duration_s",
         line=None),
    Case("scenario_missing_file", "config/scenarios/step_in_place.yaml", None, COMPOSE_RUN,
         "no_such_scenario", line=None, target_name="no_such_scenario.yaml"),
]


def line_of_edit(text, old, new):
    index = text.index(old)
    prefix = len(text[:index].splitlines()) if index else 0
    # the edit's first changed line: skip the leading part old and new share
    common = 0
    while common < min(len(old), len(new)) and old[common] == new[common]:
        common += 1
    return len((text[:index] + new[:common]).split("\n"))


def run_case(case, bin_dir):
    problems = []
    with tempfile.TemporaryDirectory(prefix=f"bad_input_{case.name}_") as tmp:
        target = os.path.join(tmp, case.target_name)
        expected_line = case.line
        if case.edit is not None:
            with open(os.path.join(ROOT, case.source), encoding="utf-8") as stream:
                text = stream.read()
            old, new = case.edit
            count = text.count(old)
            if count != 1:
                return [f"the edit's text occurs {count} times in {case.source} (expected once): "
                        f"update the case"]
            broken = text.replace(old, new)
            if case.line_of is not None:
                expected_line = broken[:broken.index(case.line_of)].count("\n") + 1
            elif expected_line is True:
                expected_line = line_of_edit(text, old, new)
            with open(target, "w", encoding="utf-8") as stream:
                stream.write(broken)
        argv = [a.format(file=target, tmp=tmp, bin=bin_dir, root=ROOT) for a in case.command]
        env = dict(os.environ, LOLA_COMPOSE_NO_BUILD="1", LOLA_BIN_DIR=bin_dir,
                   SKIP_DEFAULT_XML_FILE="1", LOLA_DOMAIN=os.environ.get("LOLA_DOMAIN", "80"))
        try:
            done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True,
                                  timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return [f"{' '.join(argv)} did not exit within {TIMEOUT_S} s"]
        output = done.stdout + done.stderr
        print(f"$ {' '.join(argv)}\n{output.strip()}\n(exit {done.returncode})")
        if done.returncode != case.expect_code:
            problems.append(f"exit code {done.returncode}, expected {case.expect_code}")
        if re.search(r"^(\[\w+\]\s+)?READY$", done.stdout, re.M):
            problems.append("a READY line was printed: something started")
        where = re.escape(target) + (rf":{expected_line}\b" if expected_line else "")
        if not re.search(where, output):
            problems.append(f"the message does not name '{target}"
                            + (f":{expected_line}:'" if expected_line else "'"))
        if case.key and case.key not in output:
            problems.append(f"the message does not contain '{case.key}'")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--list", action="store_true")
    parser.add_argument("cases", nargs="*")
    args = parser.parse_args()
    by_name = {case.name: case for case in CASES}
    if args.list:
        print("\n".join(by_name))
        return 0
    failed = 0
    for name in args.cases or list(by_name):
        if name not in by_name:
            print(f"unknown case '{name}'", file=sys.stderr)
            return 2
        problems = run_case(by_name[name], os.path.join(os.path.abspath(args.build_dir), "bin"))
        print(f"{name}: " + ("ok" if not problems else "FAILED\n  " + "\n  ".join(problems)))
        failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
