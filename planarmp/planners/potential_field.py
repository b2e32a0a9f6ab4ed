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
    from ..navigation import NavigationGrid
    from ..potential import CarPotential, FieldParams
    from . import walk_kernels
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
    chk = problem.single_checker()
    rng = np.random.default_rng(seed)
    htol = math.radians(goal_heading_tol_deg)
    counts = {"descent_steps": 0, "walk_steps": 0, "minima": 0, "walks": 0, "escapes": 0, "backtracks": 0}
    corners = robot.local_corners

    def at_goal(q):
        return math.hypot(q[0] - goal[0], q[1] - goal[1]) <= goal_tolerance and \
            abs((q[2] - goal[2] + math.pi) % (2 * math.pi) - math.pi) <= htol

    rho = robot.rho

    kernel_args = chk.polygon_kernel_args()

    def step_ok(a, b) -> bool:
        """Certified motion a -> b (compiled, on the planner's checker and its counters)."""
        return walk_kernels.step_ok(np.asarray(a, float), np.asarray(b, float), *kernel_args)

    def budget():
        if counts["descent_steps"] + counts["walk_steps"] >= max_iters:
            raise _Stuck(f"max_iters={max_iters} steps used")
        if time.perf_counter() > deadline:
            raise _Stuck(f"time limit {time_limit:g} s")

    def descend(q):
        """Descend from q; returns (path states after q, final state, U, reached goal)."""
        out, a = [], alpha
        U, g = field.value_and_gradient(q)
        hist = [U]
        while True:
            if at_goal(q):
                return out, q, U, True
            budget()
            d = -a * HEADING_WEIGHT * g
            J = robot.point_jacobians(q, corners)
            move = np.abs(np.einsum("pij,j->pi", J, d)).max(initial=0.0) * math.sqrt(2)
            if move > max_step:
                d *= max_step / move
            nq = q + d
            nq[2] = (nq[2] + math.pi) % (2 * math.pi) - math.pi
            for _ in range(6):  # shrink a step that would touch something
                if step_ok(q, nq):
                    break
                d *= 0.5
                nq = q + d
                nq[2] = (nq[2] + math.pi) % (2 * math.pi) - math.pi
            else:
                return out, q, U, False  # blocked: pressed against an obstacle
            counts["descent_steps"] += 1
            nU, ng = field.value_and_gradient(nq)
            a = a * 1.1 if nU < U else max(a * 0.5, 1e-6)
            q, U, g = nq, nU, ng
            out.append(q)
            hist.append(U)
            if len(hist) > stall_window:
                old = hist[-stall_window - 1]
                if old - U < stall_drop * min(1.0, max(old, 1e-12)) or np.linalg.norm(g) < 1e-3:
                    return out, q, U, False

    def walk(q, n):
        """n Gaussian steps from q (compiled, in chunks between budget checks); returns the kept
        states and the end."""
        out, done = [], 0
        while done < n:
            budget()
            m = min(n - done, WALK_CHUNK, max_iters - counts["descent_steps"] - counts["walk_steps"])
            steps = rng.normal(0.0, WALK_SIGMA, (m, 3))
            kept = np.empty((m, 3))
            k = walk_kernels.walk(np.asarray(q, float), steps, kept, *kernel_args)
            if k:
                out.extend(kept[:k])
                q = kept[k - 1]
            counts["walk_steps"] += m
            done += m
        return out, q

    path = [np.asarray(problem.start, float)]
    reason = None
    dead: list[np.ndarray] = []  # minima from which no walk escaped (dead ends)

    def is_dead(q) -> bool:
        return any(robot.distance(q, d) < rho for d in dead)

    try:
        seg, q, U, reached = descend(path[0])
        path += seg
        stack = [(len(path), q, U)]  # the minima along the current path: where to backtrack to
        while not reached:
            counts["minima"] += 1
            if counts["minima"] > max_minima:
                raise _Stuck(f"{max_minima} local minima visited without reaching the goal")
            for k in range(escape_walks):
                counts["walks"] += 1
                wseg, wq = walk(q, walk_steps * 2 ** k)
                dseg, dq, dU, reached = descend(wq)
                if reached or (dU < U - accept_drop and not is_dead(dq)):
                    counts["escapes"] += 1
                    path += wseg + dseg
                    q, U = dq, dU
                    stack.append((len(path), q, U))
                    break
            else:
                # a dead end: never accept it again, and go back to the previous minimum on the
                # path (Barraquand-Latombe backtracking over the graph of local minima)
                if len(stack) == 1 and escape_walks > 0:  # nowhere to go back to: walk on from here
                    continue
                if len(stack) == 1:
                    raise _Stuck(f"stuck in the local minimum at ({q[0]:.2f}, {q[1]:.2f}, "
                                 f"{math.degrees(q[2]):.0f} deg), U={U:.3f}, with escape_walks=0")
                dead.append(q)
                stack.pop()
                counts["backtracks"] += 1
                n, q, U = stack[-1]
                del path[n:]
    except _Stuck as exc:
        reason = str(exc)
    stats = dict(counts, raw_states=len(path))
    if reason is not None:
        return Result.failure("potential", f"goal not reached: {reason}", stats=stats)
    Q = np.array(path)
    if robot.distance(Q[-1], goal) > 1e-12:
        if not chk.motion_valid(Q[-1], goal):
            return Result.failure("potential", "within the goal tolerance but the join to the exact goal collides",
                                  stats=stats)
        Q = np.vstack([Q, goal])
    stats["raw_length"] = float(robot.path_length(Q))
    if smooth and len(Q) > 2:
        Q = shortcut(problem, thin(problem, Q), rng)
    return Result(planner="potential", success=True, states=Q, stats=stats)
