"""Reproduce the course report's Task 1 results: PRM (N=1000, K=15) and RRT (N=5000, step 1 deg, tolerance 3 deg).

The course report's literal RRT settings fail here: with a 1-degree step in the joint-space L1 metric,
5000 nodes never reach the goal.  The script measures that over 20 seeds and reports the
failure rate, then plans with the scenario's own [planner.rrt] settings (the course report's tolerance,
the default step of 0.2 of the space's extent), which work.  Figures: workspace with the arm
ghosted along the path, and the roadmap or tree projected on the first two joints; an
animation of the PRM path.

    python examples/arm_seed.py [OUT_DIR]
"""
import os
import sys

from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario
from planarmp.viz import animate_result, plot_result

SEED_RRT = {"max_nodes": 5000, "step_deg": 1, "goal_tolerance_deg": 3}

out = sys.argv[1] if len(sys.argv) > 1 else "out"
os.makedirs(out, exist_ok=True)
for name in ("seed-arm", "seed-arm5"):
    sc = load_scenario(name)
    literal = [run(Problem.from_scenario(sc), "rrt", seed=s, params=SEED_RRT) for s in range(20)]
    fails = sum(not r.success for r in literal)
    print(f"{name} rrt with the course report's literal settings {SEED_RRT}: {fails}/20 seeds fail "
          f"({literal[0].reason or 'ok'})", flush=True)
    plot_result(sc, literal[0], os.path.join(out, f"{name}-rrt-seed-literal.png"))
    for planner in ("prm", "rrt", "rrt-connect", "ompl:RRTConnect"):
        res = run(Problem.from_scenario(sc), planner, seed=1, scenario_params=sc.planner_params, time_limit=60)
        tag = planner.replace(":", "-")
        print(f"{name} {tag}: {'ok, length %.3f' % res.path_length if res.success else 'FAILED: ' + res.reason} "
              f"({res.time_s:.3f} s, {res.stats.get('collision_checks')} checks)", flush=True)
        plot_result(sc, res, os.path.join(out, f"{name}-{tag}.png"))
        if planner == "prm" and res.success:
            print("wrote", animate_result(sc, res, os.path.join(out, f"{name}-prm.mp4")))
