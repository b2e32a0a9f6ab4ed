"""Reproduce the seed's Task 1 results: PRM (N=1000, K=15) and RRT (N=5000, step 1 deg, tolerance 3 deg).

With the seed's RRT settings the hand RRT usually exhausts its 5000-node budget on seed-arm
(a 1-degree step in the joint-space L1 metric is tiny); the script then reports the failure
honestly and also runs RRT with a 10-degree step and a 40000-node budget.
"""
import os
import sys

from planarmp.planners import Problem, run
from planarmp.scene import load_scenario
from planarmp.viz import plot_result

out = sys.argv[1] if len(sys.argv) > 1 else "out"
os.makedirs(out, exist_ok=True)
for name in ("seed-arm", "seed-arm5"):
    sc = load_scenario(name)
    runs = [("prm", {}), ("rrt", {}), ("rrt", {"step_deg": 10, "max_nodes": 40000}), ("ompl:RRTConnect", {})]
    for planner, params in runs:
        res = run(Problem.from_scenario(sc), planner, seed=1, params=params, scenario_params=sc.planner_params)
        tag = planner.replace(":", "-") + ("-step10" if params else "")
        print(f"{name} {tag}: {'ok, length %.3f' % res.path_length if res.success else 'FAILED: ' + res.reason} "
              f"({res.time_s:.2f} s, {res.stats.get('collision_checks')} checks)")
        plot_result(sc, res, os.path.join(out, f"{name}-{tag}.png"))
