#!/usr/bin/env python3
"""Unknown flags (issue 7, DESIGN.md section 8): every executable of build/bin/lola_* and every
verb of deploy/compose, given a flag it does not know, prints its usage on stderr and exits 2,
before anything starts (no READY line, no run directory).

  unknown_flags.py --build-dir B
"""

import argparse
import glob
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
FLAG = "--no-such-flag-xyz"
# compose verbs with what they need besides the bad flag
COMPOSE_VERBS = [["demo"], ["probe"], ["run", "--scenario", "stand"], ["envelope"], ["up"],
                 ["down"], ["ps"], ["logs", "sim"], ["kill", "sim"], ["restart", "sim"],
                 ["faults"]]


def check(argv, env, problems):
    try:
        done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=30, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        problems.append(f"{' '.join(argv)}: no exit within 30 s")
        return
    verdict = []
    if done.returncode != 2:
        verdict.append(f"exit {done.returncode}, expected 2")
    if "usage" not in done.stderr.lower():
        verdict.append("no usage on stderr")
    if FLAG not in done.stderr:
        verdict.append(f"stderr does not name {FLAG}")
    if "READY" in done.stdout:
        verdict.append("printed READY")
    print(f"{' '.join(argv)}: exit {done.returncode}" + (": " + "; ".join(verdict) if verdict else ": ok"))
    if verdict:
        problems.append(f"{' '.join(argv)}: {'; '.join(verdict)}\n{done.stderr.strip()[:400]}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    args = parser.parse_args()
    bin_dir = os.path.join(os.path.abspath(args.build_dir), "bin")
    executables = sorted(glob.glob(os.path.join(bin_dir, "lola_*")))
    problems = []
    if len(executables) < 10:
        problems.append(f"only {len(executables)} lola_* executables in {bin_dir}")
    with tempfile.TemporaryDirectory(prefix="bad_input_flags_") as tmp:
        env = dict(os.environ, LOLA_COMPOSE_NO_BUILD="1", LOLA_BIN_DIR=bin_dir,
                   SKIP_DEFAULT_XML_FILE="1", LOLA_DOMAIN=os.environ.get("LOLA_DOMAIN", "80"))
        for executable in executables:
            check([executable, FLAG], env, problems)
        for verb in COMPOSE_VERBS:
            check([os.path.join(ROOT, "deploy", "compose")] + verb + [FLAG, "--runs-dir", tmp],
                  env, problems)
        check([os.path.join(ROOT, "deploy", "compose"), FLAG, "ps"], env, problems)
        if os.listdir(tmp):
            problems.append(f"a run directory was created: {os.listdir(tmp)}")
    for problem in problems:
        print("FAILED: " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
