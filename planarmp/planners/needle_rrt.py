"""needle-rrt: the course report's control RRT over the discrete turn rates, hand-written.

Each iteration draws a tip position (the goal disc with probability `goal_bias`), takes the
tree node whose tip is nearest to it, tries every allowed turn rate for one step of `step`
time units, drops the children whose arc collides or leaves the workspace (certified arc
checks), and keeps the child closest to the sample (the next closest if that one duplicates a tree node;
a node that cannot grow any more is not selected again).  It stops when a tip is within the goal
tolerance, or fails after `max_iters` iterations.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .base import Param, Problem, Result
from .needle_common import ArcChecker, control_result, goal_disc_blocked
from .registry import register


@register("needle-rrt", ("needle",), (
    Param("step", float, 1.0, "duration of one extension (time units; the tip moves r*u_phi*step)",
          lo=0, lo_open=True, hi=1e6),
    Param("max_iters", int, 5000, "iterations before giving up (the course report used 500)", lo=1, hi=10_000_000),
    Param("goal_bias", float, 0.1, "probability of sampling the goal disc instead of the workspace", lo=0, hi=1),
), "hand-written control RRT over the discrete turn rates (the course report's method)", kernels=("state-checker",))
def needle_rrt(problem: Problem, *, time_limit: float, seed: int, step: float, max_iters: int,
               goal_bias: float) -> Result:
    rng = np.random.default_rng(seed)
    robot, goal = problem.robot, problem.goal
    blocked = goal_disc_blocked(problem)
    if blocked:
        return Result.failure('needle-rrt', blocked)
    arcs = ArcChecker(problem.single_checker())
    rates = [float(w) for w in robot.turn_rates]
    (x0, x1), (y0, y1) = problem.scene.bounds
    gx, gy, tol = float(goal.position[0]), float(goal.position[1]), float(goal.tolerance)
    cap = max_iters * len(rates) + 1
    Q = np.empty((cap, 3)); parent = np.full(cap, -1); rate = np.full(cap, -1)
    full = np.zeros(cap)  # +inf for nodes that cannot grow any more
    Q[0] = problem.start
    n = 1
    seen = {_key(Q[0], step * robot.v)}
    deadline = time.perf_counter() + time_limit
    best = math.hypot(Q[0, 0] - gx, Q[0, 1] - gy)
    for it in range(1, max_iters + 1):  # noqa: B007  (`it` is the iteration count after the loop)
        if best <= tol or time.perf_counter() > deadline:
            break
        if rng.random() < goal_bias:
            r, a = tol * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
            sx, sy = gx + r * math.cos(a), gy + r * math.sin(a)
        else:
            sx, sy = rng.uniform(x0, x1), rng.uniform(y0, y1)
        near = int(np.argmin((Q[:n, 0] - sx) ** 2 + (Q[:n, 1] - sy) ** 2 + full[:n]))
        q = Q[near]
        c0 = arcs.clearance(q)
        children = sorted((math.hypot(c[0] - sx, c[1] - sy), k, c)
                          for k, c in ((k, robot.propagate1(q, w, step)) for k, w in enumerate(rates)))
        pick = None
        for _, k, child in children:  # closest to the sample first; skip duplicates of tree nodes
            key = _key(child, step * robot.v)
            if key not in seen and arcs.arc_valid(q, rates[k], step, c0=c0):
                pick = (k, child)
                break
        if pick is None:
            full[near] = np.inf  # every child exists or collides: never select this node again
            continue
        k, child = pick
        seen.add(key)
        Q[n], parent[n], rate[n] = child, near, k
        n += 1
        best = min(best, math.hypot(child[0] - gx, child[1] - gy))
    stats = {"iterations": it, "nodes": n}
    graph = {"vertices": Q[:n].copy(), "edges": np.c_[parent[1:n], np.arange(1, n)]}
    d = np.hypot(Q[:n, 0] - gx, Q[:n, 1] - gy)
    hit = np.flatnonzero(d <= tol)
    if len(hit) == 0:
        why = "time limit" if time.perf_counter() > deadline else f"max_iters={max_iters}"
        return Result.failure("needle-rrt", f"goal not reached ({why}; closest tip {d.min():.2f} from the goal)",
                              stats=stats, graph=graph)
    i, chain = int(hit[0]), []
    while parent[i] >= 0:
        chain.append(int(rate[i])); i = int(parent[i])
    chain.reverse()
    return control_result("needle-rrt", problem, chain, [step] * len(chain), stats, graph)


def _key(q, cell: float) -> tuple[int, int, int]:
    """Duplicate-pruning cell of a tip state: position on a grid of a tenth of a step, heading in
    degrees."""
    h = cell / 10.0
    return int(math.floor(q[0] / h)), int(math.floor(q[1] / h)), int(round(math.degrees(q[2]))) % 360
