#!/usr/bin/env python3
"""Makes the two sweeps of docs/comparison.md: object pose error of the joint bundle adjustment and of the
averaging baseline (fine, arm-camera module) on paper_cell, against pixel noise (0.1 to 1.0 px, every camera)
and against the number of snapshots (5 to 60). Runs `cellcal montecarlo --baseline --json` for each point and
writes SVG plots (no plotting library needed) and the numbers as JSON next to them.

Usage (from the project root, after ./setup.sh build):  python3 docs/plots/comparison_sweeps.py [--trials N]
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CELLCAL = os.path.join(ROOT, "build", "tools", "cellcal")


def run(trials, extra):
    cmd = [CELLCAL, "montecarlo", "--scenario=paper_cell", f"--trials={trials}", "--seed=1", "--baseline", "--json", "--quiet"] + extra
    out = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if not out.stdout.strip():
        sys.exit(f"{' '.join(cmd)} printed nothing: {out.stderr}")
    return json.loads(out.stdout)


def svg_plot(path, title, xlabel, ylabel, xs, series):
    """series: list of (label, colour, ys). Log y axis."""
    import math
    w, h, ml, mr, mt, mb = 640, 400, 70, 180, 40, 50
    ys_all = [y for _, _, ys in series for y in ys if y > 0]
    lo, hi = math.floor(math.log10(min(ys_all))), math.ceil(math.log10(max(ys_all)))
    x0, x1 = min(xs), max(xs)
    px = lambda x: ml + (x - x0) / (x1 - x0) * (w - ml - mr)
    py = lambda y: mt + (hi - math.log10(y)) / (hi - lo) * (h - mt - mb)
    e = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
         f'<rect width="{w}" height="{h}" fill="white"/>',
         f'<text x="{w / 2 - 60}" y="22" font-size="14">{title}</text>',
         f'<line x1="{ml}" y1="{h - mb}" x2="{w - mr}" y2="{h - mb}" stroke="black"/>',
         f'<line x1="{ml}" y1="{mt}" x2="{ml}" y2="{h - mb}" stroke="black"/>',
         f'<text x="{(ml + w - mr) / 2 - 40}" y="{h - 12}">{xlabel}</text>',
         f'<text x="14" y="{(mt + h - mb) / 2}" transform="rotate(-90 14 {(mt + h - mb) / 2})">{ylabel}</text>']
    for d in range(lo, hi + 1):
        y = py(10 ** d)
        e.append(f'<line x1="{ml}" y1="{y}" x2="{w - mr}" y2="{y}" stroke="#ddd"/>')
        e.append(f'<text x="{ml - 40}" y="{y + 4}">1e{d}</text>')
    for x in xs:
        e.append(f'<text x="{px(x) - 8}" y="{h - mb + 16}">{x:g}</text>')
    for i, (label, colour, ys) in enumerate(series):
        pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(xs, ys) if y > 0)
        e.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for x, y in zip(xs, ys):
            if y > 0:
                e.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>')
        e.append(f'<line x1="{w - mr + 10}" y1="{mt + 20 * i}" x2="{w - mr + 30}" y2="{mt + 20 * i}" stroke="{colour}" stroke-width="2"/>')
        e.append(f'<text x="{w - mr + 35}" y="{mt + 20 * i + 4}">{label}</text>')
    e.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(e) + "\n")


def sweep(name, flag, values, trials, xlabel):
    rows = []
    for v in values:
        j = run(trials, [f"--{flag}={v}"])
        o = j["kinds"]["object"]
        rows.append({flag: v, "ba_rmse_mm": o["rmse_translation_mm"], "ba_rmse_deg": o["rmse_rotation_deg"],
                     "crlb_mm": o["crlb_translation_mm"], "baseline_rmse_mm": o.get("baseline_rmse_translation_mm", 0),
                     "baseline_rmse_deg": o.get("baseline_rmse_rotation_deg", 0),
                     "baseline_median_mm": o.get("baseline_median_translation_mm", 0), "ba_median_mm": o["median_translation_mm"]})
        print(name, v, rows[-1], flush=True)
    with open(os.path.join(HERE, f"sweep_{name}.json"), "w") as f:
        json.dump(rows, f, indent=1)
    xs = [r[flag] for r in rows]
    svg_plot(os.path.join(HERE, f"sweep_{name}.svg"), f"paper_cell object pose error, {trials} trials per point", xlabel, "translation error (mm)", xs,
             [("joint BA, RMS", "#1f77b4", [r["ba_rmse_mm"] for r in rows]), ("Cramer-Rao bound", "#2ca02c", [r["crlb_mm"] for r in rows]),
              ("baseline, RMS", "#d62728", [r["baseline_rmse_mm"] for r in rows]), ("baseline, median", "#ff7f0e", [r["baseline_median_mm"] for r in rows])])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=50)
    a = ap.parse_args()
    if not os.path.exists(CELLCAL):
        sys.exit(f"{CELLCAL} not found: run ./setup.sh build first")
    sweep("pixel_noise", "pixel_noise", [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0], a.trials, "pixel noise, px (every camera)")
    sweep("snapshots", "snapshots", [5, 10, 15, 20, 30, 40, 50, 60], a.trials, "robot snapshots")


if __name__ == "__main__":
    main()
