"""Every arm and car planner at its defaults on every shipped arm and car scenario and on the
new scenes under benchmarks/scenes/ (5-8 link arms through a window and among pillars, a car in
a cup, a car through two slots about twice its width): 20 seeds, 30 s each, one
`planarmp bench` run (a fresh process per trial, the same compiled checker on both sides).

Writes benchmarks/results/defaults.md: success, median and IQR of time, median length and
median collision checks per planner and scene, and the speed ratios of the hand planners to
OMPL's measured in the same run.  Usage:
    python benchmarks/defaults.py [--runs 20] [--jobs 2] [--out out/bench-defaults]
"""
from __future__ import annotations

import argparse
import glob
import math
import os
import platform

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
SHIPPED = {"arm": ["seed-arm", "seed-arm5"], "car": ["seed-car", "car-trap", "car-slot"]}
NEW = {"arm": sorted(glob.glob(os.path.join(HERE, "scenes", "arm*.toml"))),
       "car": sorted(glob.glob(os.path.join(HERE, "scenes", "car*.toml")))}
COMMON = ["prm", "rrt", "rrt-connect", "ompl:PRM", "ompl:RRT", "ompl:RRTConnect", "ompl:RRTstar", "ompl:BITstar",
          "ompl:PRMstar"]
PLANNERS = {"arm": COMMON, "car": ["potential"] + COMMON}
RATIOS = [("rrt-connect", "ompl:RRTConnect"), ("prm", "ompl:PRM"), ("rrt", "ompl:RRT")]


def sweep_kind(kind, runs, jobs, out, time_limit):
    return sweep(SHIPPED[kind] + NEW[kind], PLANNERS[kind], runs, jobs, out, time_limit)


def label(scenario: str) -> str:
    return os.path.splitext(os.path.basename(scenario))[0] + ("" if "/" not in scenario else " (new)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", default="out/bench-defaults")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "defaults.md"))
    args = ap.parse_args()
    recs = []
    for kind in ("arm", "car"):
        recs += sweep_kind(kind, args.runs, args.jobs, os.path.join(args.out, kind), args.time_limit)
    lines = ["# Every planner at its defaults", "",
             f"`benchmarks/defaults.py`: {args.runs} seeds per cell, {args.time_limit:g} s limit, one `planarmp bench` "
             f"run per robot (`--jobs {args.jobs}`), machine {platform.machine()} with {os.cpu_count()} cores. "
             "Every OMPL planner uses the compiled checker (the hand planners' kernels). Times exclude kernel "
             "loading (`load_s`). Scenes marked (new) are under `benchmarks/scenes/`.", "",
             "| scene | planner | success | median time [s] | IQR time [s] | median length | median checks |",
             "|---|---|---|---|---|---|---|"]
    cells = {}
    for r in recs:
        cells.setdefault((label(r["scenario"]), r["planner"]), []).append(r)
    below = []
    for (sc, pl), rs in sorted(cells.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        # a run killed at the hard timeout has no planner time: count it at its wall time
        t = np.array([r["time_s"] if np.isfinite(r["time_s"]) else r["wall_s"] for r in rs], float)
        ok = [r for r in rs if r["success"]]
        med = lambda k: float(np.median([r[k] for r in ok])) if ok else math.nan
        rate = len(ok) / len(rs)
        if rate < 0.95:
            below.append(f"{pl} on {sc}: {len(ok)}/{len(rs)}")
        lines.append(f"| {sc} | `{pl}` | {len(ok)}/{len(rs)} | {np.median(t):.4f} | "
                     f"{np.percentile(t, 25):.4f}-{np.percentile(t, 75):.4f} | {med('path_length'):.2f} | "
                     f"{med('collision_checks'):.0f} |")
    lines += ["", "## Hand-written vs OMPL, same run (ratio of median times; target <= 0.5)", "",
              "| scene | " + " | ".join(f"{h} / {o}" for h, o in RATIOS) + " |", "|---|" + "---|" * len(RATIOS)]
    for sc in sorted({s for s, _ in cells}):
        row = []
        for h, o in RATIOS:
            a, b = cells.get((sc, h)), cells.get((sc, o))
            if not a or not b:
                row.append("-")
                continue
            ta, tb = (np.median([r["time_s"] if np.isfinite(r["time_s"]) else r["wall_s"] for r in x]) for x in (a, b))
            row.append(f"{ta / tb:.2f}")
        lines.append(f"| {sc} | " + " | ".join(row) + " |")
    lines += ["", "Cells below 95% success: " + ("; ".join(below) if below else "none") + "."]
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
