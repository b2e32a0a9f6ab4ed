"""Reproduce the seed's Task 1 results: PRM (N=1000, K=15) and RRT (N=5000, step 1 deg, tolerance 3 deg).

With the seed's RRT settings the hand RRT usually exhausts its 5000-node budget on seed-arm
(a 1-degree step in the joint-space L1 metric is tiny); the script then reports the failure
honestly and also runs RRT with a larger step (10 deg on seed-arm, 20 deg on seed-arm5) and a
large node budget.  Figures: workspace with the arm ghosted along the path, and the roadmap or
tree projected on the first two joints; an animation of the PRM path.
"""
import os
import sys

from planarmp.planners import Problem, run
from planarmp.scene import load_scenario
from planarmp.viz import animate_result, plot_result

out = sys.argv[1] if len(sys.argv) > 1 else "out"
os.makedirs(out, exist_ok=True)
for name, big_step in (("seed-arm", 10), ("seed-arm5", 20)):
    sc = load_scenario(name)
    runs = [("prm", {}), ("rrt", {}), ("rrt", {"step_deg": big_step, "max_nodes": 200000}), ("ompl:RRTConnect", {})]
    for planner, params in runs:
        res = run(Problem.from_scenario(sc), planner, seed=1, params=params, scenario_params=sc.planner_params,
                  time_limit=60)
        tag = planner.replace(":", "-") + (f"-step{big_step}" if params else "")
        print(f"{name} {tag}: {'ok, length %.3f' % res.path_length if res.success else 'FAILED: ' + res.reason} "
              f"({res.time_s:.2f} s, {res.stats.get('collision_checks')} checks)", flush=True)
        plot_result(sc, res, os.path.join(out, f"{name}-{tag}.png"))
        if planner == "prm" and res.success:
            print("wrote", animate_result(sc, res, os.path.join(out, f"{name}-prm.mp4")))
