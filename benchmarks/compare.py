"""Hand-written planners against OMPL's, both on the compiled checker, with OMPL on python-fcl
beside them (`[checker=fcl]`) so that the checker's share of the old gap is visible.

One `planarmp bench` run per robot (a fresh process per trial; equal N and K for the PRMs,
grown to exactly N; the default step on both sides for the RRTs), 20 seeds, 30 s limit.
Writes benchmarks/results/compare.md.  Usage:
    python benchmarks/compare.py [--runs 20] [--jobs 2] [--out out/bench-compare]
"""
from __future__ import annotations

import argparse
import math
import os
import platform

import numpy as np
from _bench import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
FCL = "[checker=fcl]"
GEOMETRIC = [("prm", "ompl:PRM"), ("rrt", "ompl:RRT"), ("rrt-connect", "ompl:RRTConnect")]
GROUPS = {
    "arm": (["seed-arm", "seed-arm5"], GEOMETRIC, ["prm.grow=false", "ompl:PRM.grow=false"]),
    "car": (["seed-car", "car-trap", "car-slot"], GEOMETRIC, ["prm.grow=false", "ompl:PRM.grow=false"]),
    "needle": (["seed-needle-1", "seed-needle-2"],
               [("needle-rrt", "ompl-control:RRT"), ("needle-lattice", "ompl-control:KPIECE1"),
                (None, "ompl-control:EST")], []),
}


def cell(rs):
    if not rs:
        return "-", math.nan
    t = float(np.median([r["time_s"] for r in rs]))
    ok = sum(r["success"] for r in rs)
    return f"{ok}/{len(rs)}, {t:.4f}", t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", default="out/bench-compare")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "compare.md"))
    ap.add_argument("--groups", default=",".join(GROUPS), help="robots to run (comma-separated): arm, car, needle")
    ap.add_argument("--no-fcl", action="store_true", help="skip the OMPL [checker=fcl] column (slow: minutes)")
    ap.add_argument("--warm-run", action="store_true",
                    help="`planarmp bench --warm-run`: each trial's process plans once untimed first")
    args = ap.parse_args()
    groups = [g.strip() for g in args.groups.split(",") if g.strip()]
    unknown = set(groups) - set(GROUPS)
    if unknown:
        ap.error(f"unknown group(s) {sorted(unknown)} (known: {', '.join(GROUPS)})")
    lines = ["# Hand-written vs OMPL on the same checker", "",
             f"`benchmarks/compare.py`: {args.runs} seeds, {args.time_limit:g} s limit, one `planarmp bench` run per "
             f"robot (`--jobs {args.jobs}`, a fresh process per trial"
             f"{', after one untimed warm run in it (`--warm-run`)' if args.warm_run else ''}), "
             f"{platform.machine()} with {os.cpu_count()} "
             "cores. Cells: successes, median time [s] (failures count with their time). `hand` and `OMPL` both "
             "use the compiled checker; `OMPL [fcl]` is the same OMPL planner with python-fcl callbacks. PRMs: "
             "N=1000, K=15 on both sides, no growing; RRTs: each side's default step (0.2 of the space's extent).",
             "", "| scene#goal | hand | OMPL | hand (compiled) | OMPL (compiled) | OMPL [fcl] | hand / OMPL | "
             "[fcl] / compiled |", "|---|---|---|---|---|---|---|---|"]
    for kind in groups:
        scenes, pairs, params = GROUPS[kind]
        planners = [p for h, o in pairs for p in ([h] if h else []) + [o] + ([] if args.no_fcl else [o + FCL])]
        recs = sweep(scenes, planners, args.runs, args.jobs, os.path.join(args.out, kind), args.time_limit, params,
                     extra=["--warm-run"] if args.warm_run else [])
        for sc in sorted({(r["scenario"], r["goal_index"]) for r in recs}):
            for h, o in pairs:
                pick = lambda name, fcl: [r for r in recs if (r["scenario"], r["goal_index"]) == sc and r["planner"] == name
                                          and (r["params"].get("checker") == "fcl") == fcl]
                ch, th = cell(pick(h, False)) if h else ("-", math.nan)
                co, to = cell(pick(o, False))
                cf, tf = cell(pick(o, True))
                ratio = "-" if math.isnan(tf) else f"{tf / to:.1f}x"
                lines.append(f"| {sc[0]}#{sc[1]} | {h or '-'} | {o} | {ch} | {co} | {cf} | {th / to:.2f} | {ratio} |")
        print("\n".join(lines), flush=True)
    text = "\n".join(lines) + "\n"
    with open(args.results, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
