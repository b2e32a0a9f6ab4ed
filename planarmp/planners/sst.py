"""sst: Stable Sparse RRT over the needle's discrete turn rates (Li, Littlefield and Bekris, "Asymptotically
optimal sampling-based kinodynamic planning", IJRR 2016), hand-written.

Each iteration draws a state, takes the cheapest active node within `best_near` of it (the nearest
when none is), and propagates it with a random allowed turn rate for a random time in
[step / 2, step] (certified arcs, as needle-rrt's).  The workspace is covered by witnesses
`witness` apart (by default 0.8 of the shortest propagation's arc): a new node is kept only if it
is the cheapest to reach its witness's neighbourhood, and the node it displaces becomes inactive
(removed when it has no children), so the tree stays sparse while every kept path is the best one
found to its region.  Costs are arc
lengths; the first path that reaches the goal disc is then improved for `max_time` seconds
(within the time limit), each improvement recorded in `progress` (seconds, best cost).
Asymptotically near-optimal over the discrete controls (SST's guarantee).  The loop is compiled
(`sst_kernels`); the random draws come from the seeded Generator in chunks.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..jit.compiled import on_warm_up
from .base import Param, Problem, Result
from .needle_common import control_result, goal_disc_blocked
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
   "cost over time", kernels=("state-checker", "sst"), deterministic=False)
def sst(problem: Problem, *, time_limit: float, seed: int, step: float, best_near: float, witness: float,
        goal_bias: float, max_time: float, max_iters: int) -> Result:
    from .sst_kernels import NeedleGeo, SSTSettings, grid_add, sst_chunk
    rng = np.random.default_rng(seed)
    robot, goal = problem.robot, problem.goal
    blocked = goal_disc_blocked(problem)
    if blocked:
        return Result.failure("sst", blocked)
    chk = problem.single_checker()
    geo = NeedleGeo(*chk.needle_args())
    rates = np.asarray(robot.turn_rates, float)
    (x0, x1), (y0, y1) = problem.scene.bounds
    d_s = witness if witness > 0 else 0.8 * robot.v * 0.5 * step
    d_bn = best_near if best_near > 0 else 2 * d_s
    gx, gy, tol = float(goal.position[0]), float(goal.position[1]), float(goal.tolerance)
    st = SSTSettings(float(d_bn), float(d_s), float(_heading_weight(problem)), gx, gy, tol)
    T, Wt = _tree(1024), _witnesses(1024)
    T.Q[0], T.active[0] = problem.start, True
    Wt.W[0], Wt.rep[0] = problem.start[:2], 0
    gT, gW = _grid(problem.scene.bounds, d_bn), _grid(problem.scene.bounds, d_s)
    grid_add(gT, T.nxt, 0, float(T.Q[0, 0]), float(T.Q[0, 1]))
    grid_add(gW, Wt.nxt, 0, float(Wt.W[0, 0]), float(Wt.W[0, 1]))
    n, nw = 1, 1
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    best, best_cost, progress, first, it = -1, math.inf, [], None, 0
    while it < max_iters and time.perf_counter() < deadline:
        m = min(CHUNK, max_iters - it)
        if n + m > len(T.cost):
            T = _tree(2 * len(T.cost), T, n)
        if nw + m > len(Wt.rep):
            Wt = _witnesses(2 * len(Wt.rep), Wt, nw)
        S = np.column_stack([rng.uniform(x0, x1, m), rng.uniform(y0, y1, m), rng.uniform(-math.pi, math.pi, m)])
        g = rng.random(m) < goal_bias
        r, a = tol * np.sqrt(rng.random(m)), rng.uniform(-math.pi, math.pi, m)
        S[g, 0], S[g, 1] = gx + r[g] * np.cos(a[g]), gy + r[g] * np.sin(a[g])
        k = rng.integers(len(rates), size=m)
        dt = rng.uniform(0.5 * step, step, m)
        n, nw, best, best_cost, done, status = sst_chunk(T, gT, n, Wt, gW, nw, S, k, dt, rates, best, best_cost,
                                                             st, geo)
        it += done
        if status == 1:
            progress.append((time.perf_counter() - t0, float(best_cost)))
            if first is None:
                first = time.perf_counter() - t0
                deadline = min(deadline, t0 + first + max_time)
    live = T.parent[:n] != -2
    stats = {"iterations": it, "nodes": int(live.sum()), "witnesses": nw, "progress": progress,
             "first_solution_s": first}
    keep = np.flatnonzero(live[1:]) + 1
    graph = {"vertices": T.Q[:n].copy(), "edges": np.c_[T.parent[keep], keep]}
    if best < 0:
        return Result.failure("sst", "goal not reached within the time limit" if it < max_iters
                              else f"goal not reached in max_iters={max_iters}", stats=stats, graph=graph)
    i, chain, times = best, [], []
    while T.parent[i] >= 0:
        chain.append(int(T.rate[i]))
        times.append(float(T.dur[i]))
        i = int(T.parent[i])
    return control_result("sst", problem, chain[::-1], times[::-1], stats, graph)


#: iterations per compiled call (the time limit is checked between calls)
CHUNK = 256


def _tree(cap: int, old=None, n: int = 0):
    """SST's node arrays with room for `cap` nodes (the first n copied from `old`)."""
    from .sst_kernels import SSTTree
    T = SSTTree(np.empty((cap, 3)), np.full(cap, -1, np.int64), np.full(cap, -1, np.int64), np.zeros(cap),
                np.zeros(cap), np.zeros(cap, np.bool_), np.zeros(cap, np.int64), np.full(cap, -1, np.int64))
    return _copied(T, old, n)


def _witnesses(cap: int, old=None, n: int = 0):
    from .sst_kernels import Witnesses
    return _copied(Witnesses(np.empty((cap, 2)), np.full(cap, -1, np.int64), np.full(cap, -1, np.int64)), old, n)


def _copied(new, old, n: int):
    if old is not None:
        for a, b in zip(new, old):
            a[:n] = b[:n]
    return new


#: most cells a search grid has (its cells widen beyond the search radius to stay within it)
MAX_CELLS = 1 << 20


def _grid(bounds, radius: float):
    """An empty grid over the workspace with cells at least `radius` wide."""
    from .sst_kernels import Grid
    (x0, x1), (y0, y1) = bounds
    cell = max(radius, math.sqrt((x1 - x0) * (y1 - y0) / MAX_CELLS), 1e-9)
    nx, ny = max(1, math.ceil((x1 - x0) / cell)), max(1, math.ceil((y1 - y0) / cell))
    return Grid(np.full(nx * ny, -1, np.int64), float(cell), float(x0), float(y0), int(nx), int(ny))


def _warm_up(kind: str) -> None:
    """Compile the SST loop on a tiny needle problem."""
    from ..scenario.scene import load_scenario
    from .base import Problem as _Problem
    sc = load_scenario("seed-needle-1")
    sst(_Problem.from_scenario(sc), time_limit=60, seed=0, step=1.0, best_near=0.0, witness=0.0, goal_bias=0.05,
        max_time=0.0, max_iters=8)


on_warm_up("sst", ("needle",))(_warm_up)
