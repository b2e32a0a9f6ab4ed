"""sst: Stable Sparse RRT over the needle's discrete turn rates (Li, Littlefield and Bekris, "Asymptotically
optimal sampling-based kinodynamic planning", IJRR 2016), hand-written in numpy.

Each iteration draws a state, takes the cheapest active node within `best_near` of it (the nearest
when none is), and propagates it with a random allowed turn rate for a random time in
[step / 2, step] (certified arcs, as needle-rrt's).  The workspace is covered by witnesses
`witness` apart (by default 0.8 of the shortest propagation's arc): a new node is kept only if it
is the cheapest to reach its witness's neighbourhood, and the node it displaces becomes inactive
(removed when it has no children), so the tree stays sparse while every kept path is the best one
found to its region.  Costs are arc
lengths; the first path that reaches the goal disc is then improved for `max_time` seconds
(within the time limit), each improvement recorded in `progress` (seconds, best cost).
Asymptotically near-optimal over the discrete controls (SST's guarantee); not compiled.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .base import Param, Problem, Result
from .needle_common import ArcChecker, control_result, goal_disc_blocked
from .registry import register


def _heading_weight(problem: Problem) -> float:
    """Units of distance a radian of heading counts in the selection metric: the turning radius."""
    r = problem.robot.min_turn_radius
    return min(r if math.isfinite(r) else 1.0, 0.1 * problem.scene.size)


@register("sst", ("needle",), (
    Param("step", float, 1.0, "longest duration of one propagation (time units)", lo=0, lo_open=True, hi=1e6),
    Param("best_near", float, 0.0, "selection radius in the workspace (units; 0: twice the witness radius)",
          lo=0, hi=1e9),
    Param("witness", float, 0.0, "witness radius (units; 0: 0.8 of the shortest propagation's arc, so a child "
                                 "leaves its parent's witness)", lo=0, hi=1e9),
    Param("goal_bias", float, 0.05, "probability of drawing a state in the goal disc", lo=0, hi=1),
    Param("max_time", float, 1.0, "seconds of optimisation after the first solution (within the time limit)",
          lo=0, hi=1e6),
    Param("max_iters", int, 10_000_000, "iterations before stopping", lo=1, hi=100_000_000),
), "hand-written Stable Sparse RRT over the discrete turn rates: sparse, asymptotically near-optimal; records "
   "cost over time", kernels=("state-checker",), deterministic=False)
def sst(problem: Problem, *, time_limit: float, seed: int, step: float, best_near: float, witness: float,
        goal_bias: float, max_time: float, max_iters: int) -> Result:
    rng = np.random.default_rng(seed)
    robot, goal = problem.robot, problem.goal
    blocked = goal_disc_blocked(problem)
    if blocked:
        return Result.failure("sst", blocked)
    arcs = ArcChecker(problem.single_checker())
    rates = np.asarray(robot.turn_rates, float)
    (x0, x1), (y0, y1) = problem.scene.bounds
    d_s = witness if witness > 0 else 0.8 * robot.v * 0.5 * step
    d_bn = best_near if best_near > 0 else 2 * d_s
    wh = _heading_weight(problem)
    gx, gy, tol = float(goal.position[0]), float(goal.position[1]), float(goal.tolerance)
    cap = 1024
    Q, parent, rate, dur = np.empty((cap, 3)), np.full(cap, -1), np.full(cap, -1), np.zeros(cap)
    cost, active, kids = np.zeros(cap), np.zeros(cap, bool), np.zeros(cap, np.int64)
    Q[0], active[0], n = problem.start, True, 1
    W = np.empty((1024, 2))  # witnesses, and the node each one keeps
    rep = np.full(1024, -1)
    W[0], rep[0], nw = problem.start[:2], 0, 1
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    best, best_cost, progress, first = -1, math.inf, [], None
    it = 0
    for it in range(1, max_iters + 1):  # noqa: B007  (`it` is the iteration count after the loop)
        if it % 64 == 0 and time.perf_counter() > deadline:
            break
        if rng.random() < goal_bias:
            r, a = tol * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
            s = np.array([gx + r * math.cos(a), gy + r * math.sin(a), rng.uniform(-math.pi, math.pi)])
        else:
            s = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)])
        idx = np.flatnonzero(active[:n])
        dth = np.abs((Q[idx, 2] - s[2] + math.pi) % (2 * math.pi) - math.pi)
        d = np.hypot(Q[idx, 0] - s[0], Q[idx, 1] - s[1]) + wh * dth
        near = idx[d <= d_bn]
        sel = int(near[np.argmin(cost[near])]) if len(near) else int(idx[np.argmin(d)])
        k = int(rng.integers(len(rates)))
        T = float(rng.uniform(0.5 * step, step))
        q = Q[sel]
        child = np.array(robot.propagate1(q, float(rates[k]), T))
        c = cost[sel] + robot.v * T
        if c >= best_cost:  # cannot lead to a better path
            continue
        dw = np.hypot(W[:nw, 0] - child[0], W[:nw, 1] - child[1])
        j = int(np.argmin(dw))
        if dw[j] > d_s:
            if nw == len(W):
                W, rep = np.resize(W, (2 * nw, 2)), np.resize(rep, 2 * nw)
            W[nw], rep[nw] = child[:2], -1
            j, nw = nw, nw + 1
        old = int(rep[j])
        if old >= 0 and cost[old] <= c:
            continue  # the witness's node is already cheaper
        if not arcs.arc_valid(q, float(rates[k]), T):
            continue
        if n == cap:
            cap *= 2
            Q, parent, rate, dur = (np.resize(Q, (cap, 3)), np.resize(parent, cap), np.resize(rate, cap),
                                    np.resize(dur, cap))
            cost, active, kids = np.resize(cost, cap), np.resize(active, cap), np.resize(kids, cap)
        Q[n], parent[n], rate[n], dur[n], cost[n], active[n], kids[n] = child, sel, k, T, c, True, 0
        kids[sel] += 1
        rep[j] = n
        if old >= 0:
            active[old] = False
            while old > 0 and not active[old] and kids[old] == 0 and old != best:  # prune a dead leaf chain
                p = parent[old]
                kids[p] -= 1
                parent[old] = -2  # removed
                old = p
        if math.hypot(child[0] - gx, child[1] - gy) <= tol and c < best_cost:
            best, best_cost = n, c
            progress.append((time.perf_counter() - t0, float(c)))
            if first is None:
                first = time.perf_counter() - t0
                deadline = min(deadline, t0 + first + max_time)
        n += 1
    live = parent[:n] != -2
    stats = {"iterations": it, "nodes": int(live.sum()), "witnesses": nw, "progress": progress,
             "first_solution_s": first}
    keep = np.flatnonzero(live[1:]) + 1
    graph = {"vertices": Q[:n].copy(), "edges": np.c_[parent[keep], keep]}
    if best < 0:
        return Result.failure("sst", "goal not reached within the time limit" if it < max_iters
                              else f"goal not reached in max_iters={max_iters}", stats=stats, graph=graph)
    i, chain, times = best, [], []
    while parent[i] >= 0:
        chain.append(int(rate[i]))
        times.append(float(dur[i]))
        i = int(parent[i])
    return control_result("sst", problem, chain[::-1], times[::-1], stats, graph)
