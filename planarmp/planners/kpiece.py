"""KPIECE, hand-written and compiled (`kpiece_kernels`): one tree grown from the frontier of a
grid over the plane, for the arm (its end effector) and the car (its reference point).

It explores where a sampling planner's uniform targets rarely lead: a long chain threading a
narrow horn (OMPL's kinematic-chain benchmark), where RRT-Connect's nearest-neighbour steering
keeps pulling the tree against the walls.  Its defaults are KPIECE's as OMPL sets them: the
range 0.2 of the space's extent (spread over the coordinates by their metric weights), border
fraction 0.9, goal bias 0.05, a failed expansion halving its cell's score; the grid's cells
1/20 of the workspace.
"""
from __future__ import annotations

import time

import numpy as np

from ..jit.compiled import on_warm_up
from .base import Param, Problem, Result, extension_step
from .registry import register

CHUNK = 256
INITIAL = 1024


def coordinate_radius(robot, range_: float) -> np.ndarray:
    """Per coordinate, how far a state near another may lie: range / (dim * weight), so that each
    coordinate's share of the metric is range / dim (OMPL's compound sampler does the same)."""
    return range_ / (robot.dim * np.asarray(robot.metric_weights, float))


class KpieceRun:
    """A KPIECE tree with its grid, grown in chunks by the compiled loop."""

    def __init__(self, tk, start: np.ndarray, goal: np.ndarray, *, cell: float, capacity: int):
        self.tk, self.robot = tk, tk.robot
        self.goal = np.ascontiguousarray(goal, float)
        (x0, x1), (y0, y1) = tk.scene.bounds
        self.size = float(cell)
        self.origin = np.array([x0, y0], float)
        gx, gy = max(1, int(np.ceil((x1 - x0) / cell))), max(1, int(np.ceil((y1 - y0) / cell)))
        self.grid = np.full((gx, gy), -1, np.int64)
        self.cells = np.zeros((gx * gy, 6), np.int64)
        self.cellf = np.zeros((gx * gy, 2))
        self.st = np.array([1, 0, 0, 1, -1], np.int64)
        dim, width = self.robot.dim, tk.clear_width
        self.Q = np.empty((capacity, dim))
        self.parent = np.full(capacity, -1, np.int64)
        self.clear = np.empty((capacity, width))
        self.nxt = np.full(capacity, -1, np.int64)
        self.node_cell = np.full(capacity, -1, np.int64)
        self.flag = np.zeros(capacity, np.int8)
        self.chain = np.empty(capacity, np.int64)
        from . import kpiece_kernels as _k
        from . import tree_kernels as _t
        self._k = _k
        start = np.ascontiguousarray(start, float)
        self.Q[0] = start
        self.flag[0] = _k.CERTIFIED
        c = _t.clearance(tk.rb, start, tk.G, tk.K, tk.lo, tk.hi, tk.W, tk.cnt, np.inf)
        _t.store_clearance(tk.rb, c, tk.W, self.clear[0])
        dg = float(self.robot.distance(start, self.goal))
        _k.add_node(0, -1, dg, tk.rb, self.Q, self.parent, self.nxt, self.node_cell, self.grid, self.origin,
                    self.size, self.cells, self.cellf, self.st)

    @property
    def n(self) -> int:
        return int(self.st[self._k.N_NODES])

    @property
    def cell_count(self) -> int:
        return int(self.st[self._k.N_CELLS])

    def grow(self, limit: int) -> None:
        """Double the node arrays (up to `limit`) when full."""
        n = self.n
        if n < len(self.Q) or len(self.Q) >= limit:
            return
        cap = min(2 * len(self.Q), limit)
        for name, fill in (("Q", None), ("parent", -1), ("clear", None), ("nxt", -1), ("node_cell", -1), ("flag", 0),
                           ("chain", 0)):
            old = getattr(self, name)
            new = np.empty((cap,) + old.shape[1:], old.dtype) if fill is None else np.full(cap, fill, old.dtype)
            new[:n] = old[:n]
            setattr(self, name, new)

    def run(self, rng: np.random.Generator, *, range_: float, border: float, goal_bias: float, fail_factor: float,
            lazy: bool, probes: int, max_nodes: int, deadline: float) -> tuple[int, bool, int]:
        """Grow until the goal is reached, `max_nodes` nodes or the deadline.  Returns (goal node or
        -1, timed out, iterations)."""
        tk, robot, goal = self.tk, self.robot, self.goal
        radius = coordinate_radius(robot, range_)
        ccap = tk.clearance_cap(range_)
        it, timed_out = 0, False
        while self.st[self._k.GOAL_NODE] < 0 and self.n < max_nodes:
            if time.perf_counter() > deadline:
                timed_out = True
                break
            self.grow(max_nodes)
            U = rng.random((CHUNK, 2 + robot.dim))
            Z = rng.standard_normal(CHUNK)
            it += self._k.kpiece_chunk(self.Q, self.parent, self.clear, self.nxt, self.node_cell, self.flag,
                                       self.grid, self.origin, self.size, self.cells, self.cellf, self.st, goal, U, Z,
                                       radius, border, goal_bias, fail_factor, lazy, probes, ccap, tk.rb, tk.G, tk.K,
                                       tk.lo, tk.hi, tk.eps, tk.ang, tk.w, tk.p, tk.W, tk.cnt, self.chain)
        return int(self.st[self._k.GOAL_NODE]), timed_out, it

    def path_to(self, i: int) -> np.ndarray:
        from .tree_planning import _chain
        return self.Q[_chain(self.parent, i)[::-1]]

    def graph(self) -> dict:
        """The tree's live nodes and edges (a lazy tree's blocked subtrees are left out)."""
        n = self.n
        live = np.flatnonzero(self.flag[:n] != self._k.DEAD)
        index = np.full(n, -1, np.int64)
        index[live] = np.arange(len(live))
        kids = live[1:]
        return {"vertices": self.Q[live].copy(), "edges": np.stack([index[self.parent[kids]], index[kids]], 1)}


@register("kpiece", ("arm", "car"), (
    Param("max_nodes", int, 200000, "node budget; failure when exhausted", lo=1, hi=5_000_000),
    Param("range", float, 0.0, "how far (robot's metric) a new state may lie from the node it grows from "
                               "(0: 0.2 of the space's extent)", lo=0, hi=1e9),
    Param("border_fraction", float, 0.9, "least share of expansions from exterior cells", lo=0.01, hi=1),
    Param("goal_bias", float, 0.05, "probability of growing toward the goal", lo=0, hi=1),
    Param("failed_expansion_score_factor", float, 0.5, "a cell's score is multiplied by it when an expansion "
                                                        "from it is blocked", lo=1e-6, hi=1),
    Param("cell", float, 0.0, "grid cell size in workspace units (0: 1/20 of the workspace's size)", lo=0, hi=1e9),
    Param("lazy", bool, True, "add a node once it and `probes` states of its motion are free, certify the "
                              "motions of a path to the goal when found (false: certify every motion first, "
                              "as KPIECE1)"),
    Param("probes", int, 8, "lazy: evenly spaced states of a new motion tested before its node is added",
          lo=0, hi=10_000)),
    "hand-written KPIECE, compiled: grows from the frontier of a grid over the plane (end effector / car "
    "point), certified motions", kernels=("trees.kpiece", "metric"))
def solve_kpiece(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, range: float,
                 border_fraction: float, goal_bias: float, failed_expansion_score_factor: float,
                 cell: float, lazy: bool, probes: int) -> Result:
    deadline = time.perf_counter() + time_limit
    rng = np.random.default_rng(seed)
    h = extension_step(problem, range)
    from .tree_planning import TreeKernel
    tk = TreeKernel(problem.robot, problem.scene, problem.checker.eps, problem.checker.packed)
    run = KpieceRun(tk, problem.start, problem.goal.state, cell=cell if cell > 0 else problem.scene.size / 20.0,
                    capacity=min(INITIAL, max_nodes + 1))
    cnt0 = run.tk.cnt.copy()
    found, timed_out, it = run.run(rng, range_=h, border=border_fraction, goal_bias=goal_bias,
                                   fail_factor=failed_expansion_score_factor, lazy=lazy, probes=probes,
                                   max_nodes=max_nodes, deadline=deadline)
    d = run.tk.cnt - cnt0
    problem.checker.state_checks += int(d[0])
    problem.checker.motion_checks += int(d[1])
    removed = int(np.count_nonzero(run.flag[:run.n] == run._k.DEAD))
    stats = {"nodes": run.n - removed, "removed": removed, "iterations": it, "cells": run.cell_count}
    if found < 0:
        why = (f"time limit reached with {run.n} nodes" if timed_out else
               f"node budget exhausted: {max_nodes} nodes without reaching the goal")
        return Result.failure("kpiece", f"{why} in {run.cell_count} cells", stats=stats, graph=run.graph())
    return Result(planner="kpiece", success=True, states=run.path_to(found), stats=stats, graph=run.graph())


@on_warm_up("trees.kpiece", ("arm", "car"))
def _warm_kpiece(kind: str) -> None:
    from .tree_planning import warm_case
    tk, a, b = warm_case(kind)
    run = KpieceRun(tk, a, b, cell=1.0, capacity=8)
    run.run(np.random.default_rng(0), range_=0.5, border=0.9, goal_bias=0.5, fail_factor=0.5, lazy=True, probes=2,
            max_nodes=8, deadline=np.inf)
