"""Anytime RRT-Connect: RRT-Connect's first solution, then repeated searches for better paths.

After each path is found it is shortcut (certified motions); every later search draws its
targets only from the informed set of the best path so far, the states x with
d(start, x) + d(x, goal) < best cost in the robot's metric (rejection sampling, which respects
the arm's joint wrap-around and the car's heading: the metric does), so each search explores
where a shorter path can lie, and the set shrinks as the cost falls.  The idea is Ferguson and
Stentz's Anytime RRTs (2006) with the informed set of Gammell et al.'s Informed RRT* (2014), on
planarmp's compiled RRT-Connect; it is anytime, not proven asymptotically optimal (its trees do
not bound their own costs, as AORRTC's do).

`progress` in the stats: (seconds since the solve began, best cost) at each improvement; the
costs never rise and the last is the returned path's.
"""
from __future__ import annotations

import time

import numpy as np

from .base import Param, Problem, Result
from .registry import register
from .rrt import _STEP, _kernel, metric_step

#: a search gives up drawing targets from an informed set this much smaller than the space
MIN_ACCEPTANCE = 1e-4


def _informed(problem: Problem, best: float):
    """sample(rng, n): n states with d(start, x) + d(x, goal) < best, by rejection."""
    robot, a, b, bounds = problem.robot, problem.start, problem.goal.state, problem.scene.bounds

    def sample(rng, n):
        out, tries = [], 0
        while sum(len(o) for o in out) < n:
            X = robot.sample(rng, 4 * n, bounds)
            tries += len(X)
            keep = robot.distance(X, a[None]) + robot.distance(X, b[None]) < best
            out.append(X[keep])
            if tries > n / MIN_ACCEPTANCE:
                raise _Converged
        return np.vstack(out)[:n]
    return sample


class _Converged(Exception):
    """The informed set is too small to sample: the best path is within rounding of optimal."""


@register("anytime-rrt-connect", ("arm", "car"), (
    Param("max_nodes", int, 200000, "node budget over both trees of each search", lo=1, hi=5_000_000),
    *_STEP,
    Param("max_time", float, 1.0, "seconds of optimisation after the first solution (within the time limit), "
                                  "as planarmp's OMPL optimisers have", lo=0, hi=1e6),
    Param("stop_cost", float, 0.0, "stop once a path at most this long is found (0: never)", lo=0, hi=1e12),
    Param("searches", int, 0, "stop after this many searches (0: only time ends them); with a count, the same "
                              "seed gives the same path wherever the time limit does not cut in", lo=0, hi=10_000_000)),
    "hand-written anytime RRT-Connect: first solution, then repeated informed searches, each path shortcut; "
    "records cost over time",
    kernels=("trees.connect", "metric"), deterministic=False)
def solve(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float, step: float,
          max_time: float, stop_cost: float, searches: int) -> Result:
    from .shortcut import shortcut
    robot = problem.robot
    rng = np.random.default_rng(seed)
    h = metric_step(problem, step, step_deg)
    kernel = _kernel(problem)
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    best, best_cost, progress, done, nodes, first = None, np.inf, [], 0, 0, None
    while time.perf_counter() < deadline and not (searches and done >= searches):
        sample = None if best is None else _informed(problem, best_cost)
        try:
            run = kernel.connect(problem.start, problem.goal.state, rng, step=h, max_nodes=max_nodes,
                                 deadline=deadline, sample=sample)
        except _Converged:
            break
        done += 1
        nodes += len(run.vertices)
        problem.checker.state_checks += run.state_checks
        problem.checker.motion_checks += run.motion_checks
        if not run.success:
            if best is None and not run.timed_out:
                return Result.failure("anytime-rrt-connect", f"node budget exhausted: {max_nodes} nodes without "
                                      f"reaching the goal", stats={"nodes": nodes, "searches": done})
            continue
        Q = shortcut(problem, run.path, rng)
        cost = float(robot.path_length(Q))
        if cost < best_cost:
            best, best_cost = Q, cost
            progress.append((time.perf_counter() - t0, cost))
        if first is None:
            first = time.perf_counter() - t0
            deadline = min(deadline, t0 + first + max_time)
        if stop_cost > 0 and best_cost <= stop_cost:
            break
    stats = {"nodes": nodes, "searches": done, "progress": progress, "first_solution_s": first}
    if best is None:
        return Result.failure("anytime-rrt-connect", "time limit reached without a path", stats=stats)
    return Result(planner="anytime-rrt-connect", success=True, states=best, stats=stats)
