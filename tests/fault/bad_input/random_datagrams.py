#!/usr/bin/env python3
"""Random bytes to the DDS ports of a running graph (issue 7, "Bad input").

Plays a scenario through deploy/compose run on DOMAIN (lockstep, so the run's result does not
depend on how much CPU the noise takes) and, while it runs, sends seeded random UDP datagrams
to every RTPS port of the domain for a bounded time: the discovery multicast port
PB + DG*d + d0 (to 239.255.0.1 and to 127.0.0.1), the user multicast port PB + DG*d + d2, and
the discovery and user unicast ports PB + DG*d + d1 + PG*p and PB + DG*d + d3 + PG*p of every
participant id p the launcher hands out (PB 7400, DG 250, PG 2, d0 0, d1 10, d2 1, d3 11: the
RTPS 2.x well-known ports). Half the datagrams are pure noise, half start with a valid RTPS
header ("RTPS", version 2.3, a vendor id, a GUID prefix) followed by random submessages, so
that they pass the first check and reach the submessage parsers.

Passes when every component of the graph is still alive at the end (compose's state.json: no
exit before the scenario's own end, no restart) and the scenario passes (exit 0).

  random_datagrams.py --domain 82 [--seconds 8] [--rate 2000] [--seed 1] [--scenario stand]
"""

import argparse
import glob
import json
import os
import random
import socket
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
PB, DG, PG, D0, D1, D2, D3 = 7400, 250, 2, 0, 10, 1, 11
PARTICIPANT_IDS = range(0, 120)  # Fast DDS picks 0.. itself; the launcher gives 10-119


def ports(domain):
    base = PB + DG * domain
    multicast = [base + D0, base + D2]
    unicast = [base + D1 + PG * p for p in PARTICIPANT_IDS] + \
              [base + D3 + PG * p for p in PARTICIPANT_IDS]
    return multicast, unicast


def datagram(rng):
    size = rng.choice([0, 1, 4, 19, 20, 21, 64, 200, 1400, rng.randint(1, 65000)])
    if rng.random() < 0.5 or size < 20:
        return rng.randbytes(size)
    header = b"RTPS" + bytes([2, 3]) + rng.choice([b"\x01\x0f", b"\x01\x01", rng.randbytes(2)]) \
        + rng.randbytes(12)
    body = bytearray()
    while len(body) < size - 20:
        kind = rng.choice([0x01, 0x06, 0x07, 0x08, 0x09, 0x0e, 0x0f, 0x12, 0x13, 0x15, 0x16,
                           rng.randint(0, 255)])
        flags = rng.randint(0, 255)
        length = rng.choice([0, 4, 8, 24, 0xFFFF, rng.randint(0, 600)])
        payload = rng.randbytes(min(length, max(0, size - 20 - len(body) - 4)))
        body += struct.pack("<BBH", kind, flags, length) + payload
    return header + bytes(body)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--seconds", type=float, default=8.0, help="how long the noise lasts")
    parser.add_argument("--rate", type=float, default=2000.0, help="datagrams per second")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--min-datagrams", type=int, default=2000,
                        help="fewer sent while the graph ran is a failure")
    parser.add_argument("--scenario", default="stand")
    parser.add_argument("--duration-s", type=float, default=20.0,
                        help="the scenario's duration [s]: long enough to outlast the noise")
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    args = parser.parse_args()
    bin_dir = os.path.join(os.path.abspath(args.build_dir), "bin")
    rng = random.Random(args.seed)
    multicast, unicast = ports(args.domain)
    with tempfile.TemporaryDirectory(prefix="bad_input_datagrams_") as tmp:
        env = dict(os.environ, LOLA_COMPOSE_NO_BUILD="1", LOLA_BIN_DIR=bin_dir,
                   SKIP_DEFAULT_XML_FILE="1")
        compose = subprocess.Popen(
            [os.path.join(ROOT, "deploy", "compose"), "run", "--scenario", args.scenario,
             "--domain", str(args.domain), "--out", os.path.join(tmp, "out"),
             "--runs-dir", os.path.join(tmp, "runs"), "--no-plots",
             "--set", f"duration_s={args.duration_s:g}"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # Start the noise once the scenario plays (every component READY).
        deadline = time.monotonic() + 120
        state_path = None
        while time.monotonic() < deadline and compose.poll() is None:
            found = glob.glob(os.path.join(tmp, "runs", "*", "state.json"))
            if found:
                state_path = found[0]
                try:
                    with open(state_path, encoding="utf-8") as stream:
                        components = json.load(stream)["components"]
                    if components and all(c["state"] == "ready" for c in components.values()):
                        break
                except (OSError, ValueError, KeyError):
                    pass
            time.sleep(0.1)
        sent = 0
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)  # never off this host
        sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        end = time.monotonic() + args.seconds
        period = 1.0 / args.rate
        next_send = time.monotonic()
        while time.monotonic() < end and compose.poll() is None:
            data = datagram(rng)
            if rng.random() < 0.2:
                target = (rng.choice(["239.255.0.1", "127.0.0.1"]), rng.choice(multicast))
            else:
                target = ("127.0.0.1", rng.choice(unicast))
            try:
                sock.sendto(data, target)
                sent += 1
            except OSError:
                pass  # too long for the socket, or nobody there (ICMP): noise all the same
            next_send += period
            pause = next_send - time.monotonic()
            if pause > 0:
                time.sleep(pause)
        sock.close()
        noise_end = time.time()
        graph_ran_through = compose.poll() is None
        print(f"random_datagrams: sent {sent} datagrams in {args.seconds:g} s to domain "
              f"{args.domain} (multicast ports {multicast}, unicast {unicast[0]}..{unicast[-1]})")
        # Alive right after the noise: no component exited or restarted.
        problems = []
        if not graph_ran_through:
            problems.append("the graph ended before the noise did (raise --duration-s)")
        if sent < args.min_datagrams:
            problems.append(f"only {sent} datagrams were sent while the graph ran "
                            f"(at least {args.min_datagrams} expected)")
        if state_path:
            with open(state_path, encoding="utf-8") as stream:
                components = json.load(stream)["components"]
            for name, component in components.items():
                # Exits up to the noise's end (the graph's own stop comes after it).
                early = [e for e in component.get("exits") or [] if e.get("at", 0) <= noise_end]
                if early or component.get("restarts"):
                    problems.append(f"{name} ended or restarted during the noise: {early}")
        else:
            problems.append("the run never started")
        try:
            output, _ = compose.communicate(timeout=300)
        except subprocess.TimeoutExpired:
            compose.kill()
            output, _ = compose.communicate()
            problems.append("the scenario did not end within 300 s")
        print(output[-3000:])
        if compose.returncode != 0:
            problems.append(f"compose run exited with {compose.returncode}")
    for problem in problems:
        print("FAILED: " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
