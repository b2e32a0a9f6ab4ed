"""The course report's section 3.4: zig-zag versus smooth needle paths.  Sweeps the speed u_phi up to 2
and the largest turn rate down to 20 deg per unit time on test case 2, for every needle planner:
success, path length, control switches, time (median over seeds).  Writes
OUT/needle-smoothness.csv and OUT/needle-smoothness.png (the course report's side-by-side pair: u_phi=1,
30 deg against u_phi=2, 20 deg, for the course report's RRT and for the lattice planner).

Usage: python examples/needle_smoothness.py [OUT_DIR] [--seeds N]"""
import argparse
import csv
import os

import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

from planarmp.planners import run
from planarmp.planners.base import Problem
from planarmp.scenario.scene import Scenario, load_scenario
from planarmp.spaces import Needle
from planarmp.viz import draw_needle_path, save

PLANNERS = ["needle-rrt", "needle-lattice", "ompl-control:RRT", "ompl-control:KPIECE1", "ompl-control:EST"]
SPEEDS = [1.0, 1.5, 2.0]
RATES = [30.0, 25.0, 20.0]


def variant(sc: Scenario, speed: float, rate_deg: float) -> Scenario:
    r = sc.robot
    robot = Needle(r.length, r.width, r.wheel_radius, speed, np.radians([-rate_deg, 0.0, rate_deg]))
    return Scenario(f"{sc.name} u_phi={speed:g} w={rate_deg:g}", sc.description, sc.source, sc.scene, robot,
                    sc.start, sc.goals)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="out")
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    base = load_scenario("seed-needle-2")
    rows = []
    jobs = [(p, s, w) for p in PLANNERS for s in SPEEDS for w in RATES]
    for planner, speed, rate in tqdm(jobs, desc="smoothness sweep"):
        sc = variant(base, speed, rate)
        res = [run(Problem.from_scenario(sc, g), planner, seed=k, time_limit=10)
               for g in range(len(sc.goals)) for k in range(args.seeds)]
        ok = [r for r in res if r.success]
        med = lambda f: float(np.median([f(r) for r in ok])) if ok else float("nan")
        rows.append({"planner": planner, "u_phi": speed, "max_turn_deg": rate, "success": len(ok) / len(res),
                     "length": med(lambda r: r.path_length), "switches": med(lambda r: r.stats["switches"]),
                     "time_s": med(lambda r: r.time_s)})
    path = os.path.join(args.out, "needle-smoothness.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader(); w.writerows(rows)
    os.replace(path + ".tmp", path)
    print(f"{'planner':22s} {'u_phi':>5s} {'w_max':>5s} {'success':>7s} {'length':>7s} {'switches':>8s} {'time':>6s}")
    for r in rows:
        print(f"{r['planner']:22s} {r['u_phi']:5.1f} {r['max_turn_deg']:5.0f} {r['success']:7.0%} {r['length']:7.1f} "
              f"{r['switches']:8.1f} {r['time_s']:6.3f}")
    fig, axes = plt.subplots(2, 2, figsize=(11, 11))
    for row, planner in enumerate(["needle-rrt", "needle-lattice"]):
        for col, (speed, rate) in enumerate([(1.0, 30.0), (2.0, 20.0)]):
            sc = variant(base, speed, rate)
            r = run(Problem.from_scenario(sc, 0), planner, seed=1)
            draw_needle_path(axes[row, col], sc, r, tree=False, footprints=40)
            info = f"length {r.path_length:.1f}, {r.stats.get('switches')} switches" if r.success else r.reason
            axes[row, col].set_title(f"{planner}: u_phi = {speed:g}, max turn {rate:g} deg/unit\n{info}", fontsize=9)
    save(fig, os.path.join(args.out, "needle-smoothness.png"))


if __name__ == "__main__":
    main()
