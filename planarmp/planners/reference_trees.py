"""The numpy RRT and RRT-Connect loops: what `rrt` and `rrt-connect` run on a checker without the
compiled tree kernels (a `BatchChecker` in the fixed-resolution mode, which only the tests build
as a second implementation).  Slow, and kept for that cross-check only: every shipped run takes
the compiled kernels (`tree_planning`)."""
from __future__ import annotations

import time

import numpy as np

from .base import Problem, Result, with_closest


class Tree:
    """Growing array of states with parents and clearances."""

    def __init__(self, root: np.ndarray, clearance: float, capacity: int):
        self.Q = np.empty((capacity, len(root)))
        self.parent = np.full(capacity, -1, int)
        self.clear = np.empty(capacity)
        self.Q[0], self.clear[0], self.n = root, clearance, 1

    def add(self, q, parent, c) -> int:
        i = self.n
        self.Q[i], self.parent[i], self.clear[i] = q, parent, c
        self.n += 1
        return i

    def path_to(self, i) -> np.ndarray:
        chain = [i]
        while self.parent[chain[-1]] >= 0:
            chain.append(self.parent[chain[-1]])
        return self.Q[chain[::-1]]

    def edges(self) -> np.ndarray:
        idx = np.arange(1, self.n)
        return np.stack([self.parent[idx], idx], 1)


class Extender:
    """Steer and certify one step at a time."""

    def __init__(self, problem: Problem, step: float):
        self.robot, self.chk, self.step = problem.robot, problem.checker, step
        self.eps = self.chk.eps

    def steer(self, a, b):
        d = float(self.robot.distance(a, b))
        if d <= self.step:
            return np.asarray(b, float), d
        return self.robot.normalize(a + (self.step / d) * self.robot.difference(a, b)), self.step

    def certified(self, a, ca, b) -> tuple[bool, float]:
        """Is the motion a -> b free (a has clearance ca)?  Returns (ok, clearance of b)."""
        cb = float(self.chk.clearance(b[None])[0])
        if cb <= self.eps:
            return False, cb
        sweep = float(self.robot.sweep_bound(a[None], b[None])[0])
        if sweep < max(ca, cb) - self.eps:
            return True, cb
        return self.chk.motion_valid(a, b), cb


def numpy_rrt(problem: Problem, rng: np.random.Generator, *, h: float, tol: float, goal_bias: float,
              max_nodes: int, time_limit: float) -> Result:
    """RRT one step at a time on the problem's checker."""
    robot, chk, goal = problem.robot, problem.checker, problem.goal.state
    ext = Extender(problem, h)
    c0 = float(chk.clearance(problem.start[None])[0])
    tree = Tree(problem.start, c0, max_nodes + 1)
    deadline = time.perf_counter() + time_limit
    bounds = problem.scene.bounds
    it = 0
    rand = robot.sample(rng, 1024, bounds)
    while tree.n < max_nodes:
        it += 1
        if it % 64 == 0 and time.perf_counter() > deadline:
            stats = {"nodes": tree.n, "iterations": it}
            why = with_closest(problem, tree.Q[:tree.n], f"time limit reached with {tree.n} nodes", stats)
            return Result.failure("rrt", why, stats=stats, graph={"vertices": tree.Q[:tree.n], "edges": tree.edges()})
        if rng.random() < goal_bias:
            target = goal
        else:
            if it % 1024 == 0:
                rand = robot.sample(rng, 1024, bounds)
            target = rand[it % 1024]
        near = robot.nearest(tree.Q, tree.n, target)
        q, _ = ext.steer(tree.Q[near], target)
        ok, cq = ext.certified(tree.Q[near], tree.clear[near], q)
        if not ok:
            continue
        i = tree.add(q, near, cq)
        if robot.distance(q, goal) <= tol:
            if robot.distance(q, goal) <= 1e-12:
                path = tree.path_to(i)
            elif chk.motion_valid(q, goal):
                path = np.vstack([tree.path_to(i), goal])
            else:
                continue
            return Result(planner="rrt", success=True, states=path,
                          stats={"nodes": tree.n, "iterations": it},
                          graph={"vertices": tree.Q[:tree.n].copy(), "edges": tree.edges()})
    stats = {"nodes": tree.n, "iterations": it}
    why = with_closest(problem, tree.Q[:tree.n],
                        f"node budget exhausted: {max_nodes} nodes without reaching the goal tolerance", stats)
    return Result.failure("rrt", why, stats=stats, graph={"vertices": tree.Q[:tree.n].copy(), "edges": tree.edges()})


def numpy_rrt_connect(problem: Problem, rng: np.random.Generator, *, h: float, max_nodes: int,
                      time_limit: float) -> Result:
    """RRT-Connect one step at a time on the problem's checker."""
    robot, chk = problem.robot, problem.checker
    ext = Extender(problem, h)
    ta = Tree(problem.start, float(chk.clearance(problem.start[None])[0]), max_nodes + 2)
    tb = Tree(problem.goal.state, float(chk.clearance(problem.goal.state[None])[0]), max_nodes + 2)
    deadline = time.perf_counter() + time_limit
    it = 0

    def graph():
        V = np.vstack([ta.Q[:ta.n], tb.Q[:tb.n]])
        return {"vertices": V, "edges": np.vstack([ta.edges(), tb.edges() + ta.n])}

    def extend(tree: Tree, target) -> tuple[int, bool]:
        near = robot.nearest(tree.Q, tree.n, target)
        q, d = ext.steer(tree.Q[near], target)
        ok, cq = ext.certified(tree.Q[near], tree.clear[near], q)
        if not ok:
            return -1, False
        return tree.add(q, near, cq), robot.distance(q, target) <= 1e-12

    a, b = ta, tb
    while ta.n + tb.n < max_nodes:
        it += 1
        if it % 32 == 0 and time.perf_counter() > deadline:
            return Result.failure("rrt-connect", "time limit reached", stats={"nodes": ta.n + tb.n, "iterations": it},
                                  graph=graph())
        target = robot.sample(rng, 1, problem.scene.bounds)[0]
        i, _ = extend(a, target)
        if i >= 0:
            qn = a.Q[i].copy()
            while ta.n + tb.n < max_nodes:
                j, reached = extend(b, qn)
                if j < 0:
                    break
                if reached:
                    pa, pb = a.path_to(i), b.path_to(j)
                    path = np.vstack([pa, pb[::-1][1:]]) if a is ta else np.vstack([pb, pa[::-1][1:]])
                    return Result(planner="rrt-connect", success=True, states=path,
                                  stats={"nodes": ta.n + tb.n, "iterations": it}, graph=graph())
        a, b = b, a
    return Result.failure("rrt-connect", f"node budget exhausted ({max_nodes} nodes)",
                          stats={"nodes": ta.n + tb.n, "iterations": it}, graph=graph())
