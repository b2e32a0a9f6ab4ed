"""The course report's Task 3: the six needle goals (2 test cases x 3 goals) as a 2x3 panel per planner,
with the needle's footprint along each path and the search tree faintly behind, plus one
animation per path of the lattice planner.  Usage: python examples/needle_seed.py [OUT_DIR]"""
import os
import sys

import matplotlib.pyplot as plt

from planarmp.planners import run
from planarmp.planners.base import Problem
from planarmp.scenario.scene import load_scenario
from planarmp.viz import animate_result, draw_needle_path, save

OUT = sys.argv[1] if len(sys.argv) > 1 else "out"
PLANNERS = ["needle-rrt", "needle-lattice", "ompl-control:RRT"]


def main():
    os.makedirs(OUT, exist_ok=True)
    cases = [load_scenario("seed-needle-1"), load_scenario("seed-needle-2")]
    for planner in PLANNERS:
        fig, axes = plt.subplots(2, 3, figsize=(15, 10))
        for row, sc in enumerate(cases):
            for col in range(3):
                res = run(Problem.from_scenario(sc, col), planner, seed=1)
                ax = axes[row, col]
                draw_needle_path(ax, sc, res)
                info = (f"length {res.path_length:.1f}, {res.stats.get('switches', 0)} switches, {res.time_s:.2f} s"
                        if res.success else f"FAILED: {res.reason}")
                gx, gy = (float(v) for v in sc.goals[col].position)
                ax.set_title(f"case {row + 1}, goal ({gx:g}, {gy:g})\n{info}", fontsize=9)
                if planner == "needle-lattice" and res.success:
                    animate_result(sc, res, os.path.join(OUT, f"needle-{sc.name[-1]}-goal{col}-lattice.mp4"))
                print(planner, sc.name, col, info, flush=True)
        fig.suptitle(f"{planner}: the course report's six needle goals", fontsize=12)
        save(fig, os.path.join(OUT, f"needle-panel-{planner.replace(':', '-')}.png"))


if __name__ == "__main__":
    main()
