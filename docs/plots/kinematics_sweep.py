#!/usr/bin/env python3
"""Makes the sweep of docs/kinematics.md: the tool point's error on held-out poses of kinematic_arm with the
declared (nominal) model and with the calibrated one, against the number of snapshots (15 to 100), from
`cellcal montecarlo --scenario=kinematic_arm --json` (100 trials each). Writes kinematics_sweep.svg and the
numbers as kinematics_sweep.json next to this file (the plot drawn by comparison_sweeps.svg_plot).

Usage (from the project root, after ./setup.sh build):  python3 docs/plots/kinematics_sweep.py [--trials N]
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CELLCAL = os.path.join(ROOT, "build", "tools", "cellcal")
sys.path.insert(0, HERE)
from comparison_sweeps import svg_plot  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--trials", type=int, default=100)
    args = parser.parse_args()
    rows = []
    for n in (15, 20, 30, 40, 60, 100):
        cmd = [CELLCAL, "montecarlo", "--scenario=kinematic_arm", f"--trials={args.trials}", f"--snapshots={n}",
               "--json", "--quiet"]
        out = subprocess.run(cmd, check=False, capture_output=True, text=True)
        if not out.stdout.strip():
            sys.exit(f"{' '.join(cmd)} printed nothing: {out.stderr}")
        j = json.loads(out.stdout)
        k = j["kinds"]["kinematics"]
        rows.append({"snapshots": n, "failed": j["failed"], "anees_per_dof": k["anees_per_dof"],
                     "anees_interval": k["anees_interval"],
                     "tool_point_mm_before": k["tool_point_mm_before"], "tool_point_mm_after": k["tool_point_mm_after"],
                     "tool_rotation_deg_before": k["tool_rotation_deg_before"],
                     "tool_rotation_deg_after": k["tool_rotation_deg_after"],
                     "worst_rmse_over_crlb": max(p["rmse_over_crlb"] for p in j["kinematic_parameters"]),
                     "seconds": j["seconds"]})
        print(rows[-1], flush=True)
    with open(os.path.join(HERE, "kinematics_sweep.json"), "w") as f:
        json.dump({"trials": args.trials, "rows": rows}, f, indent=1)
    xs = [r["snapshots"] for r in rows]
    svg_plot(os.path.join(HERE, "kinematics_sweep.svg"),
             "kinematic_arm: tool point (150 mm out) on 50 held-out poses, RMS over trials",
             "snapshots", "error (mm, deg)", xs,
             [("declared model, mm", "#c0392b", [r["tool_point_mm_before"] for r in rows]),
              ("calibrated, mm", "#2471a3", [r["tool_point_mm_after"] for r in rows]),
              ("declared model, deg", "#e59866", [r["tool_rotation_deg_before"] for r in rows]),
              ("calibrated, deg", "#7fb3d5", [r["tool_rotation_deg_after"] for r in rows])])


if __name__ == "__main__":
    main()
