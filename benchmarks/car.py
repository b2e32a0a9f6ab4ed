"""Car benchmark: the potential-field planner against the sampling planners on seed-car,
car-trap and car-slot, 20 seeds each: success, median time, path length, descent steps and
escapes used (and plain descent, without escapes, for reference).

Usage: python benchmarks/car.py [--seeds 20] [--out out/bench-car]
OMPL's RNG is process-global and seeded once, so OMPL rows are 20 successive runs of one stream.
"""
import argparse
import csv
import math
import os
import platform

import numpy as np
from tqdm import tqdm

from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario

PLANNERS = [("potential", {}), ("potential", {"escape_walks": 0}), ("prm", {}), ("rrt", {}), ("rrt-connect", {}),
            ("ompl:RRTConnect", {}), ("ompl:RRTstar", {"max_time": 1.0}), ("ompl:PRM", {})]
SCENES = ["seed-car", "car-trap", "car-slot"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", default="out/bench-car")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []
    jobs = [(sc, p, prm, s) for sc in SCENES for p, prm in PLANNERS for s in range(args.seeds)]
    cache = {n: load_scenario(n) for n in SCENES}
    for sc, p, prm, s in tqdm(jobs, desc="car benchmark"):
        pb = Problem.from_scenario(cache[sc])
        r = run(pb, p, seed=s, time_limit=args.time_limit, params=prm)
        label = p + ("" if not prm else " " + ",".join(f"{k}={v}" for k, v in prm.items()))
        rows.append({"scene": sc, "planner": label, "seed": s, "success": r.success, "time_s": r.time_s,
                     "length": r.path_length if r.success else math.nan,
                     "descent_steps": r.stats.get("descent_steps", ""), "escapes": r.stats.get("escapes", ""),
                     "walks": r.stats.get("walks", ""), "reason": r.reason or ""})
    with open(os.path.join(args.out, "car.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0])); w.writeheader(); w.writerows(rows)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; {args.seeds} seeds per scene\n")
    print("| scene | planner | success | median time [s] | median length | median descent steps | median escapes |")
    print("|---|---|---|---|---|---|---|")
    for sc in SCENES:
        for label in dict.fromkeys(r["planner"] for r in rows):
            R = [r for r in rows if r["scene"] == sc and r["planner"] == label]
            ok = [r for r in R if r["success"]]
            med = lambda k, rs: float(np.median([float(r[k]) for r in rs])) if rs and rs[0][k] != "" else math.nan
            pot = label.startswith("potential")
            print(f"| {sc} | {label} | {len(ok)}/{len(R)} | {float(np.median([r['time_s'] for r in R])):.3f} | "
                  f"{med('length', ok):.2f} | {med('descent_steps', R) if pot else '-'} | "
                  f"{med('escapes', R) if pot else '-'} |")


if __name__ == "__main__":
    main()
