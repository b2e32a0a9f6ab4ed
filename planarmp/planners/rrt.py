"""Rapidly-exploring random trees, hand-written: RRT (the course report's) and RRT-Connect.

Each tree node stores its clearance.  An extension whose sweep bound is below the clearance of
either end is certified free without any further check (a body that moves less than its
clearance cannot touch anything), so most small steps cost a single clearance evaluation.
Both planners run compiled (`tree_kernels`: numba, exact k-d tree nearest neighbours under the
robot's metric) for the arm and the car; the readable numpy loops below are the same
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

from .base import Param, Problem, Result
from .registry import register


def metric_step(problem: Problem, step: float, step_deg: float) -> float:
    """Extension step in the robot's metric: `step`, else radians(step_deg) for the arm, else
    0.2 of the space's extent."""
    if step > 0:
        return step
    if problem.robot.metric_in_radians and step_deg > 0:
        return math.radians(step_deg)
    return 0.2 * problem.robot.extent(problem.scene.bounds)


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
    h = metric_step(problem, step, step_deg)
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
            res.reason = _with_closest(problem, run.vertices, res.reason, res.stats)
        return res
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
            why = _with_closest(problem, tree.Q[:tree.n], f"time limit reached with {tree.n} nodes", stats)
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
    why = _with_closest(problem, tree.Q[:tree.n],
                        f"node budget exhausted: {max_nodes} nodes without reaching the goal tolerance", stats)
    return Result.failure("rrt", why, stats=stats, graph={"vertices": tree.Q[:tree.n].copy(), "edges": tree.edges()})


def _kernel(problem: Problem):
    from .tree_planning import TreeKernel
    return TreeKernel(problem.robot, problem.scene, problem.checker.eps, problem.checker.packed)


def _with_closest(problem: Problem, vertices: np.ndarray, why: str, stats: dict) -> str:
    """A failed single tree's reason, with its closest approach to the goal (kept in stats as
    `closest_to_goal`, in the robot's metric): a distance that stops shrinking as the tree grows
    says the goal lies beyond a passage the tree does not find, which more time rarely fixes."""
    d = float(np.min(problem.robot.distance(vertices, problem.goal.state[None])))
    stats["closest_to_goal"] = d
    return f"{why}; its closest node is {d:.3g} {problem.robot.metric_unit} from the goal"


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
    robot, chk = problem.robot, problem.checker
    rng = np.random.default_rng(seed)
    h = metric_step(problem, step, step_deg)
    if chk.method == "advance":
        run = _kernel(problem).connect(problem.start, problem.goal.state, rng, step=h, max_nodes=max_nodes,
                                       deadline=time.perf_counter() + time_limit)
        return _tree_result(problem, "rrt-connect", run, max_nodes)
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
