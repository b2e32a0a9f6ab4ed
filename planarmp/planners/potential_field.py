"""potential: gradient descent on the car's control-point potential, with randomized escapes.

Attraction: each corner is pulled along its workspace navigation function (NF1, the grid
geodesic distance to its goal position: `navigation`), which has no local minima of its own and
leads around obstacles and through openings; `navigation=false` gives the course report's straight-line
attraction.

Descent: q <- q - alpha W grad U (W weights the heading 3x, so heading and position converge
together), with the step scaled so that no control point moves more than `max_step`
workspace units; alpha grows 10% after a step that lowers U and halves after one that does
not.  Every step is a certified motion (one clearance certifies it when the clearance
exceeds the step's body sweep, else the full conservative-advancement check).

Local minima: a stall is declared when U drops by less than `stall_drop` (relative once U < 1)
over `stall_window` steps, or when |grad U| < 1e-3 away from the goal.  Escape in the manner of
Barraquand and Latombe's randomized potential field planner: a random walk (Gaussian steps,
each certified; compiled in `walk_kernels`) of 200, 400, ... steps (doubling, at most `escape_walks`
per minimum), then
descent again; the walk is kept if that reaches the goal or a minimum lower by `accept_drop`,
otherwise it is undone.  The goal is reached within `goal_tolerance` (position) and
`goal_heading_tol_deg`; the exact goal pose is then joined by a certified motion.  The path is
thinned and shortcut (certified) unless `smooth=false`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import PlannerError
from .base import Param, Problem, Result
from .registry import register
from .shortcut import shortcut, thin

HEADING_WEIGHT = np.array([1.0, 1.0, 3.0])
WALK_SIGMA = np.array([0.1, 0.1, 0.19])
#: walk steps per compiled call (the budget and the time limit are checked between calls)
WALK_CHUNK = 4096


class _Stuck(Exception):
    pass


@register("potential", ("car",), (
    Param("zeta", float, 1.0, "attractive gain", lo=0, lo_open=True, hi=1e9),
    Param("rho_goal", float, 2.0, "distance where the attraction turns from quadratic to conic "
                                  "(units; d* in the course report)", lo=0, lo_open=True, hi=1e9),
    Param("eta", float, 0.05, "repulsive gain", lo=0, hi=1e9),
    Param("q_star", float, 0.6, "repulsion range of obstacles and walls (units)", lo=0, lo_open=True, hi=1e9),
    Param("alpha", float, 0.05, "initial descent gain", lo=0, lo_open=True, hi=1e9),
    Param("max_step", float, 0.05, "largest control-point displacement per step (units)", lo=0, lo_open=True, hi=1e9),
    Param("max_iters", int, 5_000_000, "descent and walk steps in all before giving up", lo=1, hi=1_000_000_000),
    Param("escape_walks", int, 8, "random walks tried per local minimum (200, 400, ... steps)", lo=0, hi=30),
    Param("walk_steps", int, 200, "length of the first walk at a minimum (doubles per retry)", lo=1, hi=10_000_000),
    Param("max_minima", int, 500, "local minima visited (escape attempts, backtracking included) before giving up",
          lo=1, hi=1_000_000_000),
    Param("stall_window", int, 60, "steps over which progress is measured", lo=1, hi=1_000_000),
    Param("stall_drop", float, 0.02, "least potential drop over the window (relative once U < 1)", lo=0, hi=1e9),
    Param("accept_drop", float, 0.05, "a walk must lead to a minimum this much lower", lo=0, hi=1e9),
    Param("goal_tolerance", float, 0.02, "position tolerance before the exact goal is joined (units)",
          lo=0, lo_open=True, hi=1e9),
    Param("goal_heading_tol_deg", float, 1.0, "heading tolerance before the exact goal is joined (deg)",
          lo=0, lo_open=True, hi=180),
    Param("smooth", bool, True, "thin and shortcut the raw path (certified motions)"),
    Param("navigation", bool, True, "attract each control point by its workspace navigation function (NF1: "
                                    "the grid geodesic distance to its goal) instead of the straight distance"),
    Param("nav_cell", float, 0.0, "navigation grid cell (units; 0: a quarter of the car's width)", lo=0, hi=1e9),
    Param("nav_margin", float, 0.0, "navigation cells nearer an obstacle than this cost 20x to cross "
                                    "(units; 0: a quarter of the car's width)", lo=0, hi=1e9),
), "randomized potential field on the body's vertices as control points (NF1 attraction, Barraquand-Latombe escapes)",
    kernels=("state-checker", "potential", "navigation", "walk"))
def potential(problem: Problem, *, time_limit: float, seed: int, zeta: float, rho_goal: float, eta: float,
              q_star: float, alpha: float, max_step: float, max_iters: int, escape_walks: int,
              walk_steps: int, max_minima: int, stall_window: int, stall_drop: float, accept_drop: float,
              goal_tolerance: float, goal_heading_tol_deg: float, smooth: bool, navigation: bool, nav_cell: float,
              nav_margin: float) -> Result:
    from ..fields.navigation import NavigationGrid
    from ..fields.potential import CarPotential, FieldParams
    deadline = time.perf_counter() + time_limit  # building the fields is the planner's time too
    robot, goal = problem.robot, problem.goal.state
    if len(robot.rigid_body.outlines) > 1:
        raise PlannerError("potential: a body of several polygons (robot.shapes) is not supported: its control "
                           "points and repelling edges are one outline's (give one shape, or use another planner)")
    nav = None
    if navigation:
        nav = NavigationGrid(problem.scene, nav_cell if nav_cell > 0 else robot.width / 4,
                             nav_margin if nav_margin > 0 else robot.width / 4)
    field = CarPotential(robot, problem.scene, goal, FieldParams(zeta, rho_goal, eta, q_star), navigation=nav)
    settings = DescentSettings(alpha, max_step, max_iters, escape_walks, walk_steps, max_minima, stall_window,
                               stall_drop, accept_drop, goal_tolerance, math.radians(goal_heading_tol_deg),
                               time_limit)
    run = _Descent(problem, field, settings, np.random.default_rng(seed), deadline)
    try:
        path = run.plan()
    except _Stuck as exc:
        return Result.failure("potential", f"goal not reached: {exc}", stats=dict(run.counts, raw_states=len(run.path)))
    stats = dict(run.counts, raw_states=len(path))
    Q = np.array(path)
    if robot.distance(Q[-1], goal) > 1e-12:
        if not run.chk.motion_valid(Q[-1], goal):
            return Result.failure("potential", "within the goal tolerance but the join to the exact goal collides",
                                  stats=stats)
        Q = np.vstack([Q, goal])
    stats["raw_length"] = float(robot.path_length(Q))
    if smooth and len(Q) > 2:
        Q = shortcut(problem, thin(problem, Q), run.rng)
    return Result(planner="potential", success=True, states=Q, stats=stats)


@dataclass(frozen=True)
class DescentSettings:
    """How the descent steps, stalls and escapes (the planner's parameters of those names;
    `heading_tol` in radians, `time_limit` in seconds)."""

    alpha: float
    max_step: float
    max_iters: int
    escape_walks: int
    walk_steps: int
    max_minima: int
    stall_window: int
    stall_drop: float
    accept_drop: float
    goal_tolerance: float
    heading_tol: float
    time_limit: float


class _Descent:
    """One run of the planner: descents, escape walks and backtracking over the minima found,
    every step certified on the planner's own checker (`walk_kernels`, compiled)."""

    def __init__(self, problem: Problem, field, settings: DescentSettings, rng: np.random.Generator,
                 deadline: float):
        from ..fields import walk_kernels
        self.problem, self.robot, self.goal = problem, problem.robot, problem.goal.state
        self.field, self.s, self.rng, self.deadline = field, settings, rng, deadline
        self.chk = problem.single_checker()
        self._walk = walk_kernels
        self._args = self.chk.polygon_kernel_args()
        self.corners = self.robot.local_corners
        self.counts = {"descent_steps": 0, "walk_steps": 0, "minima": 0, "walks": 0, "escapes": 0, "backtracks": 0}
        self.dead: list[np.ndarray] = []  # minima from which no walk escaped (dead ends)
        self.path: list[np.ndarray] = []  # the raw path so far

    def at_goal(self, q) -> bool:
        g, s = self.goal, self.s
        return math.hypot(q[0] - g[0], q[1] - g[1]) <= s.goal_tolerance and \
            abs((q[2] - g[2] + math.pi) % (2 * math.pi) - math.pi) <= s.heading_tol

    def step_ok(self, a, b) -> bool:
        """Certified motion a -> b (compiled, on the planner's checker and its counters)."""
        return self._walk.step_ok(np.asarray(a, float), np.asarray(b, float), *self._args)

    def budget(self) -> None:
        if self.counts["descent_steps"] + self.counts["walk_steps"] >= self.s.max_iters:
            raise _Stuck(f"max_iters={self.s.max_iters} steps used")
        if time.perf_counter() > self.deadline:
            raise _Stuck(f"time limit {self.s.time_limit:g} s")

    def _step(self, q, d):
        """The state q + d, heading wrapped."""
        nq = q + d
        nq[2] = (nq[2] + math.pi) % (2 * math.pi) - math.pi
        return nq

    def descend(self, q):
        """Descend from q; returns (path states after q, final state, U, reached goal)."""
        s, field = self.s, self.field
        out, a = [], s.alpha
        U, g = field.value_and_gradient(q)
        hist = [U]
        while True:
            if self.at_goal(q):
                return out, q, U, True
            self.budget()
            d = -a * HEADING_WEIGHT * g
            J = self.robot.point_jacobians(q, self.corners)
            move = np.abs(np.einsum("pij,j->pi", J, d)).max(initial=0.0) * math.sqrt(2)
            if move > s.max_step:
                d *= s.max_step / move
            nq = self._step(q, d)
            for _ in range(6):  # shrink a step that would touch something
                if self.step_ok(q, nq):
                    break
                d *= 0.5
                nq = self._step(q, d)
            else:
                return out, q, U, False  # blocked: pressed against an obstacle
            self.counts["descent_steps"] += 1
            nU, ng = field.value_and_gradient(nq)
            a = a * 1.1 if nU < U else max(a * 0.5, 1e-6)
            q, U, g = nq, nU, ng
            out.append(q)
            hist.append(U)
            if len(hist) > s.stall_window:
                old = hist[-s.stall_window - 1]
                if old - U < s.stall_drop * min(1.0, max(old, 1e-12)) or np.linalg.norm(g) < 1e-3:
                    return out, q, U, False

    def walk(self, q, n: int):
        """n Gaussian steps from q (compiled, in chunks between budget checks); returns the kept
        states and the end."""
        out, done = [], 0
        while done < n:
            self.budget()
            m = min(n - done, WALK_CHUNK, self.s.max_iters - self.counts["descent_steps"] - self.counts["walk_steps"])
            steps = self.rng.normal(0.0, WALK_SIGMA, (m, 3))
            kept = np.empty((m, 3))
            k = self._walk.walk(np.asarray(q, float), steps, kept, *self._args)
            if k:
                out.extend(kept[:k])
                q = kept[k - 1]
            self.counts["walk_steps"] += m
            done += m
        return out, q

    def is_dead(self, q) -> bool:
        return any(self.robot.distance(q, d) < self.robot.rho for d in self.dead)

    def plan(self) -> list[np.ndarray]:
        """The raw path from the start to within the goal's tolerance; raises _Stuck."""
        s, counts = self.s, self.counts
        path = self.path
        path.append(np.asarray(self.problem.start, float))
        seg, q, U, reached = self.descend(path[0])
        path += seg
        stack = [(len(path), q, U)]  # the minima along the current path: where to backtrack to
        while not reached:
            counts["minima"] += 1
            if counts["minima"] > s.max_minima:
                raise _Stuck(f"{s.max_minima} local minima visited without reaching the goal")
            for k in range(s.escape_walks):
                counts["walks"] += 1
                wseg, wq = self.walk(q, s.walk_steps * 2 ** k)
                dseg, dq, dU, reached = self.descend(wq)
                if reached or (dU < U - s.accept_drop and not self.is_dead(dq)):
                    counts["escapes"] += 1
                    path += wseg + dseg
                    q, U = dq, dU
                    stack.append((len(path), q, U))
                    break
            else:
                # a dead end: never accept it again, and go back to the previous minimum on the
                # path (Barraquand-Latombe backtracking over the graph of local minima)
                if len(stack) == 1 and s.escape_walks > 0:  # nowhere to go back to: walk on from here
                    continue
                if len(stack) == 1:
                    raise _Stuck(f"stuck in the local minimum at ({q[0]:.2f}, {q[1]:.2f}, "
                                 f"{math.degrees(q[2]):.0f} deg), U={U:.3f}, with escape_walks=0")
                self.dead.append(q)
                stack.pop()
                counts["backtracks"] += 1
                n, q, U = stack[-1]
                del path[n:]
        return path
