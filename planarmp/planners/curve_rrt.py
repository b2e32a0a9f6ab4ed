"""RRT for car-like cars: the curves are the steering function.

From the tree node nearest a sample (by curve length: the node nearest is chosen among the
k-d tree's nearest in (x, y, rho heading), which ignores the curves, plus every node added since
the tree was last rebuilt; `curves.nearest_by_curve` computes a candidate's curve only when its
straight distance does not already exceed the best curve so far), the car drives `step` along
the shortest curve toward the sample (a part of a shortest curve is the shortest curve between
its ends, so the edge is that curve again); every edge is certified along its curve.  Edges run
parent -> child, the way the car drives, so the tree is right for forward-only (Dubins) cars
too.  Near the goal (within `tol` of curve length) the exact goal pose is joined by a certified
curve.
"""
from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from ..jit.compiled import on_warm_up
from ..spaces.curves import nearest_by_curve
from .base import Problem, Result

#: nodes added between k-d tree rebuilds; candidates taken from the tree per query
REBUILD, CANDIDATES = 64, 12


def curve_rrt(problem: Problem, rng: np.random.Generator, *, step: float, tol: float, goal_bias: float,
              max_nodes: int, deadline: float) -> Result:
    robot, bounds = problem.robot, problem.scene.bounds
    chk = problem.single_checker()
    goal = np.asarray(problem.goal.state, float)
    Q = np.empty((min(max_nodes, 4096) + 1, 3))
    parent = np.full(len(Q), -1, np.int64)
    Q[0], n = problem.start, 1
    tree, built = None, 0
    it = 0

    def nearest(target) -> int:
        cand = np.arange(built, n, dtype=np.int64)
        if tree is not None:
            X, _, p = robot.kdtree_coords(target[None], bounds)
            _, idx = tree.query(X[0], k=min(CANDIDATES, built), p=p)
            cand = np.concatenate([np.atleast_1d(idx).astype(np.int64), cand])
        return int(nearest_by_curve(robot.curve_kind, Q, cand, target, robot.turning_radius))

    def graph():
        return {"vertices": Q[:n].copy(), "edges": np.stack([parent[1:n], np.arange(1, n)], 1)}

    while n < max_nodes:
        it += 1
        if time.perf_counter() > deadline:
            return Result.failure("rrt", f"time limit reached with {n} nodes", stats={"nodes": n, "iterations": it},
                                  graph=graph())
        target = goal if rng.random() < goal_bias else robot.sample(rng, 1, bounds)[0]
        i = nearest(target)
        curve = robot.curve(Q[i], target)
        q = target.copy() if curve.length <= step else curve.pose_at(step)
        if not chk.motion_valid(Q[i], q):
            continue
        if n == len(Q):
            Q = np.vstack([Q, np.empty_like(Q)])
            parent = np.concatenate([parent, np.full(len(parent), -1, np.int64)])
        Q[n], parent[n] = q, i
        n += 1
        if n - built > REBUILD:
            X, box, _ = robot.kdtree_coords(Q[:n], bounds)
            tree, built = cKDTree(X, boxsize=box), n
        dg = float(robot.distance(q, goal))
        if dg <= tol and (dg == 0.0 or chk.motion_valid(q, goal)):
            chain = [n - 1]
            while parent[chain[-1]] >= 0:
                chain.append(int(parent[chain[-1]]))
            path = Q[chain[::-1]]
            if dg > 0:
                path = np.vstack([path, goal])
            return Result(planner="rrt", success=True, states=path, stats={"nodes": n, "iterations": it},
                          graph=graph())
    return Result.failure("rrt", f"node budget exhausted: {max_nodes} nodes without reaching the goal",
                          stats={"nodes": n, "iterations": it}, graph=graph())


@on_warm_up("curve-rrt")
def _warm_up(kind: str) -> None:
    """This module and scipy's k-d tree imported, and a tree queried once, before any timer (the
    car-like rrt runs here; scipy's first import takes 0.2-0.5 s)."""
    X = np.arange(10.0).reshape(5, 2)
    cKDTree(X).query(X[:1], k=2)
