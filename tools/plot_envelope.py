#!/usr/bin/python3
"""Polar plot of a push envelope (deploy/compose envelope's envelope.json).

usage: tools/plot_envelope.py ENVELOPE_JSON [--out envelope.png]

One closed line per stabilizer mode: the largest impulse survived [N s] in each push direction
(0 deg = +x forward, 90 deg = +y left); the LIPM capturability bound dashed. The legend says
which stabilizer actually ran (from the runs' output).
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def closed(angles_deg, values):
    pairs = sorted(zip(angles_deg, values))
    a = [math.radians(p[0]) for p in pairs]
    v = [p[1] for p in pairs]
    if len(a) > 2:
        a.append(a[0] + 2 * math.pi)
        v.append(v[0])
    return a, v


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("envelope")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    try:
        with open(args.envelope, encoding="utf-8") as stream:
            d = json.load(stream)
    except (OSError, json.JSONDecodeError) as error:
        raise SystemExit(f"plot_envelope: {args.envelope}: {error}")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.envelope)), "envelope.png")
    fig = plt.figure(figsize=(7.5, 7.5))
    ax = fig.add_subplot(111, projection="polar")
    curve = d["lipm"]["curve"]
    ax.plot([math.radians(c[0]) for c in curve], [c[1] for c in curve], "k--", linewidth=1.2,
            label="LIPM capturability bound")
    for mode in d["stabilizer_modes"]:
        rows = [r for r in d["results"] if r["stabilizer_mode"] == mode]
        if not rows:
            continue
        a, v = closed([r["direction_deg"] for r in rows], [r["max_impulse_Ns"] for r in rows])
        ran = sorted({r["stabilizer_ran"] for r in rows})
        ax.plot(a, v, "o-", linewidth=1.6, label=f"{mode} ({'; '.join(ran)})")
    ax.set_theta_zero_location("N")   # +x (forward) up, +y (left) to the left
    ax.set_theta_direction(1)
    ax.set_title(f"largest push survived [N s], {d['gait']}, backend {d['backend']}\n"
                 f"{d['push']['duration_s']:g} s at the torso, {d['push']['phase']:g} step after a liftoff "
                 f"of the {d['lipm']['swing_side']} foot"
                 + (f", survived at {d['push']['steps']} push steps" if d["push"].get("steps", 1) > 1 else ""),
                 fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
