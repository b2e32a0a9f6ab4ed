"""Arm benchmark: hand `prm` vs `ompl:PRM` at equal N and K, hand `rrt` vs `ompl:RRT` at equal
step, on seed-arm and seed-arm5, >= 20 seeds each, plus the speed reference (og.PRM driven by a
pure-Python checker at 2% motion resolution, `arm_reference.py`) on fewer seeds.

Every trial runs in its own process through `planarmp bench` (results, OMPL logs and
results.db under --out).  Prints success, median and IQR of time, collision checks and path
length per planner, and the target ratios.  Usage:
    python benchmarks/arm.py [--runs 20] [--reference-runs 5] [--jobs 1] [--out out/bench-arm]
"""
import argparse
import math
import os
import platform

import numpy as np
from _bench import sweep as bench_sweep

HERE = os.path.dirname(os.path.abspath(__file__))
STEP = {"seed-arm": 10, "seed-arm5": 20}  # RRT step (deg) used by both rrt and ompl:RRT


def sweep(scenario, planners, params, runs, out, jobs, time_limit):
    env = dict(os.environ, PLANARMP_PLUGINS="arm_reference",
               PYTHONPATH=HERE + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return bench_sweep([scenario], planners, runs, jobs, out, time_limit, params, env)


def stats(rs):
    t = np.array([r["time_s"] for r in rs], float)
    ok = [r for r in rs if r["success"]]
    med = lambda k: float(np.median([r[k] for r in ok])) if ok else math.nan
    return {"n": len(rs), "ok": len(ok), "t50": float(np.median(t)), "t25": float(np.percentile(t, 25)),
            "t75": float(np.percentile(t, 75)), "checks": med("collision_checks"), "length": med("path_length")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--reference-runs", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", default="out/bench-arm")
    args = ap.parse_args()
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
             f"{args.runs} seeds ({args.reference_runs} for the reference); --jobs {args.jobs}", "",
             "| scene | planner | settings | success | median time [s] | IQR [s] | median checks | median length |",
             "|---|---|---|---|---|---|---|---|"]
    ratios = []
    for sc, step in STEP.items():
        params = [f"rrt.step_deg={step}", f"ompl:RRT.step_deg={step}", "rrt.max_nodes=1000000"]
        main_recs = sweep(sc, ["prm", "ompl:PRM", "rrt", "ompl:RRT"], params, args.runs,
                          os.path.join(args.out, sc), args.jobs, 180)
        ref_recs = sweep(sc, ["reference:og.PRM"], [], args.reference_runs, os.path.join(args.out, sc + "-reference"),
                         args.jobs, 300)
        S = {}
        for name in ("prm", "ompl:PRM", "reference:og.PRM", "rrt", "ompl:RRT"):
            rs = [r for r in main_recs + ref_recs if r["planner"] == name]
            S[name] = s = stats(rs)
            setting = {"prm": "N=1000 K=15, certified", "ompl:PRM": "N=1000 K=15, FCL + certified validator",
                       "reference:og.PRM": "N=1000 K=15, Python checker, 2% resolution",
                       "rrt": f"step {step} deg, tol 3 deg, certified",
                       "ompl:RRT": f"range {step} deg, tol 3 deg, FCL + certified validator"}[name]
            lines.append(f"| {sc} | {name} | {setting} | {s['ok']}/{s['n']} | {s['t50']:.3f} | "
                         f"{s['t25']:.3f}-{s['t75']:.3f} | {s['checks']:.0f} | {s['length']:.2f} |")
        ratios.append(f"- {sc}: reference og.PRM / prm = {S['reference:og.PRM']['t50'] / S['prm']['t50']:.1f}x "
                      f"(target >= 15x); ompl:PRM / prm = {S['ompl:PRM']['t50'] / S['prm']['t50']:.1f}x (target > 1); "
                      f"ompl:RRT / rrt = {S['ompl:RRT']['t50'] / S['rrt']['t50']:.1f}x (target >= 5x)")
    text = "\n".join(lines + ["", "Ratios of median times, measured in the same run:"] + ratios)
    print(text)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "arm.md"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
