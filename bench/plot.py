#!/usr/bin/env python3
"""Draws docs/plots/performance.svg from the JSON of a `cellcal bench --sweep=... --json` run: wall time of each
step against the number of corners, log-log, with a line of slope 1 (time proportional to size) for reference.
Needs python3-matplotlib (apt-get install python3-matplotlib).

Usage: build/tools/cellcal bench --scenario=large_cell --sweep=30,100,300,1000,3000 --json > sweep.json
       python3 bench/plot.py sweep.json docs/plots/performance.svg
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(source, target):
    cases = json.load(open(source))["cases"]
    corners = [c["corners"] for c in cases]
    series = [
        ("read", lambda c: c["read_seconds"]),
        ("initialise", lambda c: c["initialize_seconds"]),
        ("plain solve (solver's formulation)", lambda c: c["plain_solve"]["fast_seconds"]),
        ("plain solve (reference formulation)", lambda c: c["plain_solve"].get("reference_seconds")),
        ("whole solve (cellcal solve)", lambda c: c["solve"]["seconds"]),
        ("covariance", lambda c: c["solve"]["covariance_seconds"]),
    ]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, get in series:
        points = [(n, get(c)) for n, c in zip(corners, cases) if get(c)]
        if points:
            ax.plot(*zip(*points), marker="o", label=label)
    lo, hi = min(corners), max(corners)
    ax.plot([lo, hi], [1e-5 * lo, 1e-5 * hi], "k--", linewidth=0.8, label="slope 1 (linear)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("corners observed")
    ax.set_ylabel("wall time (s)")
    ax.set_title(f"{cases[0]['scenario']}: time against size ({', '.join(str(c['snapshots']) for c in cases)} snapshots)")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(target)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
