"""One lola_closed_loop run of a scenario file with some of its keys changed: what the MPC's
closed-loop ctests (fig7_order_test.py, walk_mpc_test.py, closed_loop_observer_test.py,
recovery_holds_test.py) are made of."""
import json
import os
import subprocess
import sys

import yaml


def run(closed_loop, scenario, edit, workdir, name, extra_args=()):
    """Runs `scenario` after edit(dict) changed it (written to workdir/name.yaml), with
    lola_closed_loop's `extra_args`; returns (the scenario, the metrics JSON). Exits the test
    if lola_closed_loop itself failed (0: criteria held, 4: not)."""
    with open(scenario) as f:
        s = yaml.safe_load(f)
    edit(s)
    path = os.path.join(workdir, f"{name}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(s, f)
    done = subprocess.run([closed_loop, "--scenario", path, *extra_args], capture_output=True, text=True,
                          timeout=300)
    if done.returncode not in (0, 4):
        sys.exit(f"lola_closed_loop failed ({done.returncode}) for {name}: {done.stderr[-2000:]}")
    return s, json.loads(done.stdout)


def verdict(failures, success):
    """Prints the failures, or `success` without any; the test's exit code."""
    if failures:
        print("\n".join(failures))
        return 1
    print(success)
    return 0
