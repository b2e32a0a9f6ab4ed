"""Imported once by the benchmark's fork server: loads planarmp, OMPL and the compiled (numba)
kernels of the hand-written planners, so that each forked trial starts warm.

Only hand-written planners run here, on tiny budgets; OMPL's process-global RNG is never
touched, so every trial still seeds it itself."""
from ..planners.base import Problem
from ..planners.registry import planners, run
from ..scene import load_scenario

planners()
for _name, _planner, _params in (("seed-arm", "prm", {"samples": 20}), ("seed-arm", "rrt", {"max_nodes": 20}),
                                 ("seed-car", "prm", {"samples": 20}),
                                 ("seed-car", "potential", {"max_iters": 20, "escape_walks": 0}),
                                 ("seed-needle-2", "needle-lattice", {"max_expansions": 3}),
                                 ("seed-needle-2", "needle-rrt", {"max_iters": 3})):
    try:
        run(Problem.from_scenario(load_scenario(_name)), _planner, seed=0, time_limit=5.0, params=_params)
    except Exception:  # warming up is best effort: a trial compiles what it needs anyway
        pass
