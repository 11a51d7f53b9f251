#!/usr/bin/env python3
"""A rogue participant on the domain of a running graph (issue 7, "Bad input", messages).

Plays step_in_place (20 s, lockstep: time for the refusals to show, see rogue.cpp) through deploy/compose run on DOMAIN and runs
bad_input_rogue on the same domain once the graph runs. Lockstep on purpose: every reader of
the loop is RELIABLE there, so each rogue sample is delivered and checked (in realtime a
KEEP_LAST 1 reader may overwrite it before it is read, and the counts would vary), and the
run is deterministic apart from where the rogue's samples fall.

Passes when the rogue's verdict holds (each consumer's refusal counter grew by at least the
samples sent to it, no bad device/command seen) and the scenario passes.

  rogue_graph.py --domain 81 [--topics LIST] [--kinds LIST]
"""

import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
# Every topic with every kind of malformed sample.
TOPICS = ("device/state,control/joint_command,device/command,plan,user/command,sim/push,health,"
          "estimate,stabilizer,control/modification,sim/truth,sim/control,sensors")
KINDS = "nan,inf,wrong_size,stale_tick,future_tick,out_of_limit"
MIN_TOUCHDOWNS = 18  # 23 in an undisturbed run (0.8 s steps from t = 0.8 s)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--topics", default=TOPICS)
    parser.add_argument("--kinds", default=KINDS)
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    args = parser.parse_args()
    bin_dir = os.path.join(os.path.abspath(args.build_dir), "bin")
    problems = []
    with tempfile.TemporaryDirectory(prefix="bad_input_rogue_") as tmp:
        env = dict(os.environ, LOLA_COMPOSE_NO_BUILD="1", LOLA_BIN_DIR=bin_dir,
                   SKIP_DEFAULT_XML_FILE="1")
        compose = subprocess.Popen(
            [os.path.join(ROOT, "deploy", "compose"), "run", "--scenario", "step_in_place",
             "--set", "duration_s=20", "--domain", str(args.domain),
             "--out", os.path.join(tmp, "out"), "--runs-dir", os.path.join(tmp, "runs"),
             "--no-plots"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        verdict = os.path.join(tmp, "rogue.json")
        # the rogue waits for the graph's sensors itself (up to 120 s)
        rogue = subprocess.run(
            [os.path.join(bin_dir, "bad_input_rogue"), "--domain", str(args.domain),
             "--out", verdict, "--topics", args.topics, "--kinds", args.kinds],
            cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
        print(rogue.stdout + rogue.stderr)
        if rogue.returncode != 0:
            problems.append(f"bad_input_rogue exited with {rogue.returncode}")
        try:
            output, _ = compose.communicate(timeout=300)
        except subprocess.TimeoutExpired:
            compose.kill()
            output, _ = compose.communicate()
            problems.append("the scenario did not end within 300 s")
        print(output[-2500:])
        if compose.returncode != 0:
            problems.append(f"compose run exited with {compose.returncode} (the scenario failed)")
        # The success criteria alone would pass a robot that stopped stepping and stood (a
        # planner reset by a stray sample does that): the gait must have gone on.
        metrics_path = os.path.join(tmp, "out", "metrics.json")
        if os.path.exists(metrics_path):
            with open(metrics_path, encoding="utf-8") as stream:
                touchdowns = json.load(stream).get("foot_placement_error_m", {}).get("touchdowns", 0)
            print(f"rogue_graph: {touchdowns} touchdowns")
            if touchdowns < MIN_TOUCHDOWNS:
                problems.append(f"{touchdowns} touchdowns in 20 s of stepping in place "
                                f"(at least {MIN_TOUCHDOWNS}: the gait was abandoned)")
        else:
            problems.append("no metrics.json")
        if os.path.exists(verdict):
            with open(verdict, encoding="utf-8") as stream:
                result = json.load(stream)
            if not result["checks"]:
                problems.append("no topic was checked")
            if result["device_commands_seen"] < 200:  # the hal's, while the rogue ran
                problems.append(f"only {result['device_commands_seen']} device commands seen")
    for problem in problems:
        print("FAILED: " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
