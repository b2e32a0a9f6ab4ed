"""Rapidly-exploring random trees, hand-written: RRT (the seed's) and RRT-Connect.

Each tree node stores its clearance.  An extension whose sweep bound is below the clearance of
either end is certified free without any further check (a body that moves less than its
clearance cannot touch anything), so most small steps cost a single clearance evaluation.
For the arm, `rrt` runs the same loop compiled (`_rrt_arm`: numba, with an exact k-d tree for
the wrapped joint metric); the car uses the numpy loop below.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..errors import PlannerError
from ._rrt_arm import kd_arrays, rrt_chunk
from .base import Param, Problem, Result
from .registry import register


def metric_step(problem: Problem, step: float, step_deg: float, default_frac: float = 0.02) -> float:
    """Extension step in the robot's metric: `step`, else radians(step_deg) for the arm, else a
    fraction of the workspace size."""
    if step > 0:
        return step
    if problem.robot.kind == "arm":
        if step_deg <= 0:
            raise PlannerError("step_deg must be positive")
        return math.radians(step_deg)
    return default_frac * problem.scene.size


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


_STEP = (Param("step_deg", float, 1.0, "arm: extension step in degrees (joint-space L1 metric)"),
         Param("step", float, 0.0, "extension step in the robot's metric; overrides step_deg (car default: 2% of the workspace)"))


@register("rrt", ("arm", "car"), (
    Param("max_nodes", int, 5000, "node budget; failure when exhausted"),
    *_STEP,
    Param("goal_bias", float, 0.05, "probability of sampling the goal"),
    Param("goal_tolerance_deg", float, 3.0, "arm: within this L1 joint distance (deg) join the exact goal"),
    Param("goal_tolerance", float, 0.0, "within this metric distance join the exact goal; overrides goal_tolerance_deg")),
    "hand-written RRT (the seed's): step extension, goal bias, goal tolerance joined by a checked edge")
def solve_rrt(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float, step: float,
              goal_bias: float, goal_tolerance_deg: float, goal_tolerance: float) -> Result:
    robot, chk = problem.robot, problem.checker
    rng = np.random.default_rng(seed)
    h = metric_step(problem, step, step_deg)
    tol = goal_tolerance if goal_tolerance > 0 else (math.radians(goal_tolerance_deg) if robot.kind == "arm" else h)
    goal = problem.goal.state
    if robot.kind == "arm" and chk.method == "advance":
        return _rrt_arm_compiled(problem, rng, h, tol, max_nodes, goal_bias, time_limit)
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
            return Result.failure("rrt", f"time limit reached with {tree.n} nodes",
                                  stats={"nodes": tree.n, "iterations": it}, graph={"vertices": tree.Q[:tree.n], "edges": tree.edges()})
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
    return Result.failure("rrt", f"node budget exhausted: {max_nodes} nodes without reaching the goal tolerance",
                          stats={"nodes": tree.n, "iterations": it},
                          graph={"vertices": tree.Q[:tree.n].copy(), "edges": tree.edges()})


def _rrt_arm_compiled(problem: Problem, rng, h: float, tol: float, max_nodes: int, goal_bias: float,
                      time_limit: float) -> Result:
    """`rrt` for the arm with the compiled inner loop (same algorithm, same certification)."""
    robot, chk = problem.robot, problem.checker
    ob = chk.obstacles
    (x0, x1), (y0, y1) = problem.scene.bounds
    bounds = np.array([x0, x1, y0, y1], float)
    dim = robot.dim
    Q = np.empty((max_nodes + 1, dim)); parent = np.full(max_nodes + 1, -1, np.int64); clear = np.empty(max_nodes + 1)
    Q[0], clear[0] = problem.start, float(chk.clearance(problem.start[None])[0])
    counter = np.zeros(2, np.int64)
    kd = kd_arrays(max_nodes + 1, dim)
    goal = np.asarray(problem.goal.state, float)
    n, it, found, appended = 1, 0, -1, False
    deadline = time.perf_counter() + time_limit
    timed_out = False
    while n < max_nodes:
        if time.perf_counter() > deadline:
            timed_out = True
            break
        targets = robot.sample(rng, 2048, problem.scene.bounds)
        use_goal = rng.random(2048) < goal_bias
        n, found, appended, k = rrt_chunk(Q, parent, clear, n, goal, targets, use_goal, h, tol, max_nodes,
                                          robot.base, robot.lengths, bounds, ob.V, ob.K, ob.lo, ob.hi,
                                          robot.lever, robot.lever_parts, chk.eps, counter, kd)
        it += k
        if found >= 0:
            break
    chk.state_checks += int(counter[0])
    chk.motion_checks += int(counter[1])
    edges = np.stack([parent[1:n], np.arange(1, n)], 1)
    graph = {"vertices": Q[:n].copy(), "edges": edges}
    stats = {"nodes": n, "iterations": it}
    if found < 0:
        why = f"time limit reached with {n} nodes" if timed_out else \
            f"node budget exhausted: {max_nodes} nodes without reaching the goal tolerance"
        return Result.failure("rrt", why, stats=stats, graph=graph)
    chain = [found]
    while parent[chain[-1]] >= 0:
        chain.append(int(parent[chain[-1]]))
    path = Q[chain[::-1]]
    if appended:
        path = np.vstack([path, goal])
    return Result(planner="rrt", success=True, states=path, stats=stats, graph=graph)


@register("rrt-connect", ("arm", "car"), (
    Param("max_nodes", int, 20000, "node budget over both trees"),
    Param("step_deg", float, 5.0, "arm: extension step in degrees (joint-space L1 metric)"),
    Param("step", float, 0.0, "extension step in the robot's metric; overrides step_deg")),
    "hand-written RRT-Connect: two trees, extend one, greedily connect the other")
def solve_rrt_connect(problem: Problem, *, time_limit: float, seed: int, max_nodes: int, step_deg: float,
                      step: float) -> Result:
    robot, chk = problem.robot, problem.checker
    rng = np.random.default_rng(seed)
    h = metric_step(problem, step, step_deg)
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
