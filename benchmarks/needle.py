"""Needle benchmark: every needle planner on both seed cases and all six goals, >= 20 seeds.

Reports success, median time, median arc length and control switches per planner and goal,
the forward Dubins lower bound into each goal disc (obstacles ignored) and whether that bound's
path is itself collision-free, and how often the course report's 500-iteration budget suffices for the
hand RRT.  Usage: python benchmarks/needle.py [--seeds 20] [--out out/bench-needle]
"""
import argparse
import csv
import math
import os
import platform

import numpy as np
from tqdm import tqdm

from planarmp.planners import registry
from planarmp.planners.base import Problem
from planarmp.planners.needle_common import ArcChecker
from planarmp.scenario.scene import load_scenario
from planarmp.spaces.disc_bounds import shortest_to_disc

PLANNERS = [("needle-lattice", {}), ("needle-rrt", {}), ("needle-rrt", {"max_iters": 500}),
            ("ompl-control:RRT", {}), ("ompl-control:KPIECE1", {}), ("ompl-control:EST", {})]


def bound_free(pb) -> tuple[float, bool]:
    robot = pb.robot
    L, side, turn, straight = shortest_to_disc(pb.start, pb.goal.position, pb.goal.tolerance, robot.min_turn_radius)
    wmax = float(np.abs(robot.turn_rates).max())
    arcs = ArcChecker(pb.single_checker())
    q, ok = pb.start, True
    for w, t in ((side * wmax, turn / wmax), (0.0, straight / robot.v)):
        if t > 0:
            ok &= arcs.arc_valid(q, w, t)
            q = robot.propagate1(q, w, t)
    return L, bool(ok)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--out", default="out/bench-needle")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []
    goals = [(name, g) for name in ("seed-needle-1", "seed-needle-2") for g in range(3)]
    jobs = [(n, g, p, prm, s) for n, g in goals for p, prm in PLANNERS for s in range(args.seeds)]
    cache = {n: load_scenario(n) for n, _ in goals}
    for n, g, p, prm, s in tqdm(jobs, desc="needle benchmark"):
        pb = Problem.from_scenario(cache[n], g)
        r = registry.run(pb, p, seed=s, time_limit=args.time_limit, params=prm)
        label = p + ("" if not prm else " " + ",".join(f"{k}={v}" for k, v in prm.items()))
        rows.append({"case": n, "goal": g, "planner": label, "seed": s, "success": r.success, "time_s": r.time_s,
                     "length": r.path_length if r.success else math.nan,
                     "switches": r.stats.get("switches", math.nan) if r.success else math.nan,
                     "reason": r.reason or ""})
    with open(os.path.join(args.out, "needle.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0])); w.writeheader(); w.writerows(rows)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; {args.seeds} seeds\n")
    print("| case/goal | Dubins bound (free?) | planner | success | median time [s] | median length | x bound | median switches |")
    print("|---|---|---|---|---|---|---|---|")
    for n, g in goals:
        L, free = bound_free(Problem.from_scenario(cache[n], g))
        for label in dict.fromkeys(r["planner"] for r in rows):
            R = [r for r in rows if r["case"] == n and r["goal"] == g and r["planner"] == label]
            ok = [r for r in R if r["success"]]
            med = lambda k: float(np.median([r[k] for r in ok])) if ok else math.nan
            print(f"| {n[-1]}/{g} | {L:.1f} ({'free' if free else 'blocked'}) | {label} | {len(ok)}/{len(R)} | "
                  f"{float(np.median([r['time_s'] for r in R])):.3f} | {med('length'):.1f} | {med('length') / L:.2f} | "
                  f"{med('switches'):.0f} |")
    fails = [r for r in rows if not r["success"]]
    if fails:
        print("\nfailure reasons:", sorted({(r["planner"], r["reason"][:70]) for r in fails})[:12])


if __name__ == "__main__":
    main()
