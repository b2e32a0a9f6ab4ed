"""Car-like cars: hybrid-astar against OMPL's planners (on OMPL's Dubins / Reeds-Shepp spaces)
and the hand-written prm and rrt, on every shipped car-like scene: 20 seeds, 10 s, one
`planarmp bench` run (a fresh process per trial, every planner on the compiled checker, every
motion certified along its curve).

Writes benchmarks/results/carlike.md: success, median time, median length, median number of
cusps per planner and scene, and hybrid-astar's targets: 100% success, median <= 0.1 s, and a
median path no longer than 1.1 x the shortest path any planner found on the scene over all runs.
Usage:
    python benchmarks/carlike.py [--runs 20] [--jobs 2] [--out out/bench-carlike]
"""
from __future__ import annotations

import argparse
import math
import os
import platform

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = {"reeds-shepp": ["parking-parallel", "parking-garage", "three-point-turn"], "dubins": ["dubins-slalom"]}
COMMON = ["hybrid-astar", "prm", "rrt", "ompl:RRT", "ompl:RRTstar", "ompl:PRM", "ompl:BITstar"]
# RRTConnect and PRM* refuse a Dubins car (they drive edges backwards)
PLANNERS = {"reeds-shepp": COMMON + ["ompl:RRTConnect", "ompl:PRMstar"], "dubins": COMMON}


def _median(rs, key):
    vals = [r[key] for r in rs if r.get(key) is not None]
    return float(np.median(vals)) if vals else math.nan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--out", default="out/bench-carlike")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "carlike.md"))
    args = ap.parse_args()
    recs = []
    for steering, scenes in SCENES.items():
        recs += sweep(scenes, PLANNERS[steering], args.runs, args.jobs, os.path.join(args.out, steering),
                      args.time_limit)
    lines = ["# Car-like cars: Hybrid A* against OMPL and the hand-written sampling planners", "",
             f"`benchmarks/carlike.py`: {args.runs} seeds per cell, {args.time_limit:g} s limit, one `planarmp bench` "
             f"run per steering (`--jobs {args.jobs}`), machine {platform.machine()} with {os.cpu_count()} cores. "
             "OMPL's planners run on OMPL's DubinsStateSpace / ReedsSheppStateSpace with the compiled checker "
             "and a motion validator that certifies the curve; every returned path is re-verified along its "
             "curves. Times exclude kernel loading. Lengths are curve lengths; cusps are changes of driving "
             "direction.", "",
             "| scene | planner | success | median time [s] | median length | shortest length | median cusps |",
             "|---|---|---|---|---|---|---|"]
    cells: dict = {}
    for r in recs:
        cells.setdefault((r["scenario"], r["planner"]), []).append(r)
    best = {}
    for (sc, _), rs in cells.items():
        for r in rs:
            if r["success"]:
                best[sc] = min(best.get(sc, math.inf), r["path_length"])
    verdicts = []
    for (sc, pl), rs in sorted(cells.items()):
        ok = [r for r in rs if r["success"]]
        t = _median(rs, "time_s")
        length = _median(ok, "path_length")
        lines.append(f"| {sc} | `{pl}` | {len(ok)}/{len(rs)} | {t:.4f} | {length:.2f} | "
                     f"{min((r['path_length'] for r in ok), default=math.nan):.2f} | {_median(ok, 'cusps'):.0f} |")
        if pl == "hybrid-astar":
            ratio = length / best[sc] if sc in best else math.nan
            met = len(ok) == len(rs) and t <= 0.1 and ratio <= 1.1
            verdicts.append(f"| {sc} | {len(ok)}/{len(rs)} | {t:.4f} | {ratio:.3f} | {'met' if met else 'NOT met'} |")
    lines += ["", "## hybrid-astar's targets: 100% success, median time <= 0.1 s, median length <= 1.1 x the "
              "shortest path any planner found on the scene", "",
              "| scene | success | median time [s] | median length / shortest | targets |", "|---|---|---|---|---|",
              *verdicts]
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
