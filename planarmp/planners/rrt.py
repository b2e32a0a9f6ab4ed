"""Rapidly-exploring random trees, hand-written: RRT (the course report's) and RRT-Connect.

Each tree node stores its clearance.  An extension whose sweep bound is below the clearance of
either end is certified free without any further check (a body that moves less than its
clearance cannot touch anything), so most small steps cost a single clearance evaluation.
Both planners run compiled (`tree_kernels`: numba, exact k-d tree nearest neighbours under the
robot's metric) for the arm and the car; the numpy loops of `reference_trees` are the same
algorithms, used when the problem's checker certifies motions by fixed resolution instead.

The default extension step is 0.2 of the configuration space's extent in the robot's metric
(the rule OMPL uses for its range): for an n-link arm 0.2 n pi rad of summed joint motion,
for the car 0.2 (workspace diagonal + rho pi).  With certified motions a long step costs few
checks where space is free, which is why the course report's 1-degree step fails within 5000 nodes.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .base import Param, Problem, Result, extension_step, with_closest
from .registry import register

_STEP = (Param("step_deg", float, 0.0, "arm: extension step in degrees of summed joint motion (0: the default "
                                        "step, 0.2 of the space's extent)", lo=0, hi=1e6),
         Param("step", float, 0.0, "extension step in the robot's metric; overrides step_deg (0: the default step)",
               lo=0, hi=1e9))


@register("rrt", ("arm", "car", "carlike"), (
    Param("max_nodes", int, 200000, "node budget; failure when exhausted", lo=1, hi=5_000_000),
    *_STEP,
    Param("goal_bias", float, 0.05, "probability of sampling the goal", lo=0, hi=1),
    Param("goal_tolerance_deg", float, 3.0, "arm: within this L1 joint distance (deg) join the exact goal",
          lo=0, hi=1e6),
    Param("goal_tolerance", float, 0.0, "within this metric distance join the exact goal; "
                                        "overrides goal_tolerance_deg", lo=0, hi=1e9)),
    "hand-written RRT (the course report's): step extension, goal bias, goal tolerance joined by a checked edge",
    kernels=("trees.rrt", "metric", "state-checker@carlike", "curve-rrt@carlike"))
def solve_rrt(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float, step: float,
              goal_bias: float, goal_tolerance_deg: float, goal_tolerance: float) -> Result:
    robot, chk = problem.robot, problem.checker
    rng = np.random.default_rng(seed)
    h = extension_step(problem, step, step_deg)
    tol = goal_tolerance if goal_tolerance > 0 else (math.radians(goal_tolerance_deg) if robot.metric_in_radians
                                                     else h)
    goal = problem.goal.state
    if robot.kind == "carlike":  # the curves steer
        from .curve_rrt import curve_rrt  # loaded by its warm-up unit ("curve-rrt")
        return curve_rrt(problem, rng, step=h, tol=tol, goal_bias=goal_bias, max_nodes=max_nodes,
                         deadline=time.perf_counter() + time_limit)
    if chk.method == "advance":
        run = _kernel(problem).rrt(problem.start, goal, rng, step=h, tol=tol, max_nodes=max_nodes,
                                   goal_bias=goal_bias, deadline=time.perf_counter() + time_limit)
        res = _tree_result(problem, "rrt", run, max_nodes)
        if not res.success:
            res.reason = with_closest(problem, run.vertices, res.reason, res.stats)
        return res
    from .reference_trees import numpy_rrt
    return numpy_rrt(problem, rng, h=h, tol=tol, goal_bias=goal_bias, max_nodes=max_nodes, time_limit=time_limit)


def _kernel(problem: Problem):
    from .tree_planning import TreeKernel
    return TreeKernel(problem.robot, problem.scene, problem.checker.eps, problem.checker.packed)


def _tree_result(problem: Problem, name: str, run, max_nodes: int) -> Result:
    """A Result from a compiled tree run; its evaluations are counted on the problem's checker."""
    chk = problem.checker
    chk.state_checks += run.state_checks
    chk.motion_checks += run.motion_checks
    n = len(run.vertices)
    stats = {"nodes": n, "iterations": run.iterations}
    graph = {"vertices": run.vertices, "edges": run.edges}
    if not run.success:
        why = f"time limit reached with {n} nodes" if run.timed_out else \
            f"node budget exhausted: {max_nodes} nodes without reaching the goal"
        return Result.failure(name, why, stats=stats, graph=graph)
    return Result(planner=name, success=True, states=run.path, stats=stats, graph=graph)


@register("rrt-connect", ("arm", "car"), (
    Param("max_nodes", int, 200000, "node budget over both trees", lo=1, hi=5_000_000),
    *_STEP),
    "hand-written RRT-Connect: two trees, extend one, greedily connect the other",
    kernels=("trees.connect", "metric"))
def solve_rrt_connect(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float,
                      step: float) -> Result:
    chk = problem.checker
    rng = np.random.default_rng(seed)
    h = extension_step(problem, step, step_deg)
    if chk.method == "advance":
        run = _kernel(problem).connect(problem.start, problem.goal.state, rng, step=h, max_nodes=max_nodes,
                                       deadline=time.perf_counter() + time_limit)
        return _tree_result(problem, "rrt-connect", run, max_nodes)
    from .reference_trees import numpy_rrt_connect
    return numpy_rrt_connect(problem, rng, h=h, max_nodes=max_nodes, time_limit=time_limit)
