"""AORRTC: RRT-Connect's first solution, then cost-bounded searches that only find better paths.

Wilson, Thomason, Kingston and Gammell, "AORRTC: Almost-surely asymptotically optimal planning
with RRT-Connect" (RA-L 2025).  The first search is planarmp's compiled RRT-Connect; its path is
shortcut (certified motions) and its cost c* bounds every later search.  Each later search is
RRT-Connect in the space of (state, cost-to-come) (`aox_kernels`): targets drawn uniformly from
the informed set of c* (`informed`), a cost bound drawn per target, neighbours chosen under that
bound, so a connection is a path cheaper than c*; the path is shortcut, c* falls, and the next
search starts.  Each search is probabilistically complete in the augmented space, which makes the
sequence almost-surely asymptotically optimal (the AO-x argument); the searches stop at the time
limit, or `max_time` after the first solution, or at `stop_cost`.

Costs are those of `objective` (`objectives`: length, clearance or length+clearance).
`progress` in the stats: (seconds since the solve began, best cost) at each improvement; the
costs never rise and the last is the returned path's (`cost`, with `objective`, in the stats).
"""
from __future__ import annotations

import time

import numpy as np

from .base import Param, Problem, Result, extension_step
from .informed import Converged, informed_sampler
from .objectives import PARAMS as OBJECTIVE_PARAMS
from .objectives import Objective
from .registry import register
from .rrt import _STEP, _kernel


@register("aorrtc", ("arm", "car", "carlike"), (
    Param("max_nodes", int, 200000, "node budget over both trees of each search", lo=2, hi=5_000_000),
    *_STEP,
    Param("max_time", float, 1.0, "seconds of optimisation after the first solution (within the time limit), "
                                  "as planarmp's OMPL optimisers have", lo=0, hi=1e9),
    Param("stop_cost", float, 0.0, "stop once a path at most this cost is found (0: never)", lo=0, hi=1e12),
    Param("searches", int, 0, "stop after this many searches (0: only time ends them); with a count, the same "
                              "seed gives the same path wherever the time limit does not cut in", lo=0, hi=10_000_000),
    *OBJECTIVE_PARAMS),
    "hand-written AORRTC (Wilson et al. 2025): RRT-Connect's first solution, then cost-bounded searches in the "
    "cost-augmented space over the informed set, each path shortcut; asymptotically optimal, records cost over time "
    "(car-like cars: hybrid-astar's first path, then the searches along curves)",
    kernels=("trees.connect", "trees.aox", "metric", "state-checker@carlike", "navigation@carlike",
             "curve-aox@carlike"), deterministic=False)
def solve(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float, step: float,
          max_time: float, stop_cost: float, searches: int, objective: str, clearance_weight: float) -> Result:
    from .aox_kernels import Cost
    from .shortcut import shortcut
    robot, start, goal = problem.robot, problem.start, problem.goal.state
    obj = Objective.of(problem, objective, clearance_weight)
    h = extension_step(problem, step, step_deg)
    if robot.kind == "carlike":
        from .curve_aorrtc import curve_aorrtc  # loaded by its warm-up unit ("curve-aox")
        return curve_aorrtc(problem, time_limit=time_limit, seed=seed, max_nodes=max_nodes, step=h, max_time=max_time,
                            stop_cost=stop_cost, searches=searches)
    rng = np.random.default_rng(seed)
    cost_tuple = Cost(obj.w_len, obj.w_clear, obj.offset, obj.min_rate)

    def motion_cost(A, B):
        return obj.motion_costs(problem, A, B)
    kernel = _kernel(problem)
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    best, best_cost, progress, done, nodes, first = None, np.inf, [], 0, 0, None
    lowest = obj.min_rate * float(robot.distance(start[None], goal[None])[0])
    while time.perf_counter() < deadline and not (searches and done >= searches):
        if best is None:
            run = kernel.connect(start, goal, rng, step=h, max_nodes=max_nodes, deadline=deadline)
        else:
            try:
                sample = informed_sampler(robot, start, goal, best_cost / obj.min_rate, problem.scene.bounds)
                run = kernel.aox(start, goal, rng, c_max=best_cost, sample=sample, step=h, max_nodes=max_nodes,
                                 deadline=deadline, cost=cost_tuple)
            except Converged:
                break
        done += 1
        nodes += len(run.vertices)
        problem.checker.state_checks += run.state_checks
        problem.checker.motion_checks += run.motion_checks
        if not run.success:
            if best is None and not run.timed_out:
                return Result.failure("aorrtc", f"node budget exhausted: {max_nodes} nodes without reaching the "
                                      f"goal", stats={"nodes": nodes, "searches": done})
            continue
        if first is None:  # the first path counts from when it is found; shortcutting it comes after
            first = time.perf_counter() - t0
            deadline = min(deadline, t0 + first + max_time)
            best, best_cost = run.path, obj.path_cost(problem, run.path)
            progress.append((first, best_cost))
        Q = shortcut(problem, run.path, rng, cost=None if objective == "length" else motion_cost)
        cost = obj.path_cost(problem, Q)
        if cost < best_cost:
            best, best_cost = Q, cost
            progress.append((time.perf_counter() - t0, cost))
        if (stop_cost > 0 and best_cost <= stop_cost) or best_cost <= lowest * (1 + 1e-9):
            break
    stats = {"nodes": nodes, "searches": done, "progress": progress, "first_solution_s": first,
             "objective": objective, "cost": best_cost}
    if best is None:
        return Result.failure("aorrtc", "time limit reached without a path", stats=stats)
    return Result(planner="aorrtc", success=True, states=best, stats=stats)
