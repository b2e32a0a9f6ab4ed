"""Writes the example notebooks (outputs stripped) from the cells below: one per task.

    python examples/notebooks/make_notebooks.py

Each notebook ends with checks, so the test suite (tests/test_notebooks.py) executing it also
tests what it shows."""
from __future__ import annotations

import os

import nbformat

HERE = os.path.dirname(os.path.abspath(__file__))

NOTEBOOKS = {
    "arm": ("An n-link planar arm among obstacles", [
        "import planarmp\nfrom planarmp import Scenario",
        "arm = Scenario.arm(links=[2, 2, 1.5, 1, 1], base=(0, 0), obstacles=[[(3, 1), (5, 1), (5, 3), (3, 3)]],\n"
        "                   start={'joints_deg': [0, 0, 0, 0, 0]}, goal={'end_effector': [-4, 3]},\n"
        "                   bounds=((-8, 8), (-8, 8)))\narm  # the scene, the arm at its start and goal",
        "res = planarmp.plan(arm, planner='rrt-connect', seed=1, time_limit=10)\nres",
        "print(res.success, round(res.path_length, 3), res.stats['collision_checks'])\n"
        "assert res.success and res.states.shape[1] == 5",
    ]),
    "car": ("A rectangular car in SE(2), and the potential field", [
        "import planarmp",
        "res = planarmp.plan('seed-car', planner='potential', seed=0, time_limit=30)\nres",
        "assert res.success, res.reason\nprint(round(res.path_length, 3), 'units in', round(res.time_s, 3), 's')",
    ]),
    "parking": ("Parking a car-like car: a path, then a trajectory within its limits", [
        "import planarmp\nfrom planarmp import Scenario",
        "car = Scenario.car(length=4.0, width=1.8, steering='reeds-shepp', turning_radius=4.5,\n"
        "                   wheelbase=2.8, limits={'speed': 2.5, 'accel': 1.0, 'steer_rate': 0.5},\n"
        "                   start=(21, 5, 0), goal=(13.75, 1.15, 0), bounds=((0, 32), (0, 9)),\n"
        "                   obstacles=[[(5, 0.2), (9.5, 0.2), (9.5, 2), (5, 2)], [(18, 0.2), (22.5, 0.2), (22.5, 2), (18, 2)],\n"
        "                              [(12, 7), (16.5, 7), (16.5, 8.8), (12, 8.8)]])\n"
        "car",
        "res = planarmp.plan(car, planner='hybrid-astar', seed=0, time_limit=20)\nres",
        "from planarmp.viz import plot_trajectory_panels\n\n"
        "tr = res.trajectory\nprint(f'{tr.duration:.1f} s to park, {len(tr.cusp_times)} cusps')\n"
        "plot_trajectory_panels(tr);",
        "import numpy as np\n\nassert res.success and tr.samples[0, 4] == 0 and tr.samples[-1, 4] == 0\n"
        "assert np.abs(tr.column('v')).max() <= 2.5 + 1e-9",
    ]),
    "needle": ("A steerable needle: control planning over discrete turn rates", [
        "import planarmp",
        "res = planarmp.plan('seed-needle-1', planner='needle-lattice', seed=0, time_limit=20)\nres",
        "assert res.success and res.controls is not None\nprint(len(res.controls), 'arcs')",
    ]),
    "grids": ("Grid mazes: A*, Dijkstra, JPS", [
        "from planarmp.grid.mazes import make_maze\nfrom planarmp.grid.search import search\n\n"
        "grid = make_maze(128, 'perfect', 3)",
        "results = {alg: search(grid, (127, 0), (0, 127), alg, 8) for alg in ('astar-octile', 'dijkstra', 'jps')}\n"
        "for alg, r in results.items():\n    print(f'{alg:13s} cost {r.cost:.2f}, {r.expansions} expanded')",
        "costs = {round(r.cost, 6) for r in results.values()}\nassert len(costs) == 1, costs",
    ]),
    "benchmark": ("Comparing planners in one call: a DataFrame of runs", [
        "import planarmp\nfrom planarmp import Scenario",
        "arm = Scenario.arm(links=[2, 2, 1.5, 1, 1], obstacles=[[(3, 1), (5, 1), (5, 3), (3, 3)]],\n"
        "                   start={'joints_deg': [0, 0, 0, 0, 0]}, goal={'end_effector': [-4, 3]},\n"
        "                   bounds=((-8, 8), (-8, 8)))\n"
        "df = planarmp.bench([arm, 'seed-car'], ['rrt-connect', 'prm', 'ompl:RRTConnect'], runs=3, time_limit=10,\n"
        "                    jobs=2, out='bench-out')  # out: also the usual directory (logs, results.db, plots)\n"
        "df.head()",
        "summary = df.groupby(['scenario', 'planner'])[['success', 'time_s', 'path_length']].median()\nsummary",
        "ax = df[df.scenario == 'arm'].boxplot(column='time_s', by='planner', figsize=(6, 4))\n"
        "ax.set_yscale('log'); ax.set_ylabel('time [s]');",
        "assert len(df) == 18 and set(df.scenario) == {'arm', 'seed-car'} and df.success.all()\n"
        "assert sorted(df[(df.scenario == 'arm') & (df.planner == 'prm')].seed) == [0, 1, 2]\n"
        "assert (df.time_s > 0).all() and (df.collision_checks > 0).all()\n"
        "assert len(planarmp.load_bench('bench-out')) == len(df)  # the same runs, read back from the directory",
    ]),
}


def main() -> None:
    for name, (title, cells) in NOTEBOOKS.items():
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_markdown_cell(f"# {title}")] + [nbformat.v4.new_code_cell(c) for c in cells]
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, os.path.join(HERE, f"{name}.ipynb"))
    print(f"wrote {len(NOTEBOOKS)} notebooks in {HERE}")


if __name__ == "__main__":
    main()
