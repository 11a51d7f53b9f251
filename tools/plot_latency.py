#!/usr/bin/python3
"""Plots bus probe round trips: RTT over the run and the distribution (CCDF), one curve per run.

usage: tools/plot_latency.py OUT.png LABEL=samples.csv [LABEL=samples.csv ...]
The CSV files are what `lola_bus_probe --role ping --samples FILE` writes (tick,rtt_us).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402


def read_samples(path):
    ticks, rtts = [], []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != ["tick", "rtt_us"]:
            raise SystemExit(f"{path}: expected the columns tick,rtt_us, got {reader.fieldnames}")
        for line, row in enumerate(reader, start=2):
            try:
                ticks.append(int(row["tick"]))
                rtts.append(float(row["rtt_us"]))
            except ValueError:
                raise SystemExit(f"{path}:{line}: not a number: {row}")
    return ticks, rtts


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = argv[1]
    fig, (ax_time, ax_ccdf) = plt.subplots(1, 2, figsize=(12, 4.5))
    for spec in argv[2:]:
        label, path = spec.split("=", 1)
        try:
            ticks, rtts = read_samples(path)
        except OSError as e:
            raise SystemExit(f"{path}: {e.strerror}")
        if not rtts:
            raise SystemExit(f"{path}: no samples")
        ax_time.plot(ticks, rtts, ".", markersize=1.5, label=label)
        ordered = sorted(rtts)
        n = len(ordered)
        ax_ccdf.step(ordered, [1.0 - i / n for i in range(n)], where="post", label=label)
    ax_time.set_xlabel("sample (1 per ms)")
    ax_time.set_ylabel("round trip [µs]")
    ax_time.set_yscale("log")
    ax_time.set_title("round trip over the run")
    ax_ccdf.set_xscale("log")
    ax_ccdf.set_yscale("log")
    ax_ccdf.set_xlabel("round trip [µs]")
    ax_ccdf.set_ylabel("share of samples slower")
    ax_ccdf.set_title("distribution (CCDF): p99 at 1e-2")
    ax_ccdf.axhline(0.5, color="grey", linewidth=0.5)
    ax_ccdf.axhline(0.01, color="grey", linewidth=0.5)
    for ax in (ax_time, ax_ccdf):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"plot: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
