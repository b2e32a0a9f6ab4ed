"""Shared needle helpers: certified arc checks and control reproduction."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..spaces.needle import Needle

if TYPE_CHECKING:
    from ..validity.batch import BatchChecker


def arcs_valid(chk: BatchChecker, S: np.ndarray, omega: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(E,) certified validity of the arcs from tip states S with turn rates omega for times T."""
    return chk.arcs_valid(S, omega, T)


def controls_reproduce(robot: Needle, Q, controls, durations, tol: float = 1e-6) -> bool:
    """Integrating controls[i] for durations[i] from Q[i] lands on Q[i+1]; every control allowed."""
    Q, U, D = np.asarray(Q, float), np.asarray(controls, float), np.asarray(durations, float)
    if U.shape != (len(Q) - 1, 2) or D.shape != (len(Q) - 1,) or np.any(D < 0):
        return False
    if np.any(np.abs(U[:, 0] - robot.speed) > 1e-9):
        return False
    if not np.all(np.min(np.abs(U[:, 1:2] - robot.turn_rates[None]), axis=1) < 1e-9):
        return False
    P = robot.propagate(Q[:-1], U[:, 1], D)
    err = np.abs(robot.difference(P, Q[1:]))
    scale = max(1.0, robot.v * D.max(initial=1), float(np.abs(Q[:, :2]).max(initial=0)))  # relative to the magnitudes
    return bool(np.all(err[:, :2] <= tol * scale) and np.all(err[:, 2] <= 1e-6))


class ArcChecker:
    """Certified validity of single needle arcs over a single-state checker.

    A tip state with clearance c certifies every state whose body points are within c of it:
    along an arc with turn rate w, body points move at most (v + rho |w|) per unit time, so a
    state certifies (c - eps) / (v + rho |w|) of time on either side (conservative advancement,
    bisection cover).  The compiled checker does the whole arc in one compiled call; over FCL
    the cover runs in Python (`FclChecker.cover`).  Arcs count as motion checks.
    """

    def __init__(self, checker):
        self.chk = checker
        self.robot: Needle = checker.robot
        self.scene = checker.scene
        self.eps = checker.eps
        self._compiled = hasattr(checker, "arc_valid")

    def clearance(self, q) -> float:
        return self.chk.clearance(q)

    def arc_valid(self, q, omega: float, T: float, c0: float | None = None, c1: float | None = None) -> bool:
        """Certified: the tip stays in the bounds and the body touches nothing along the arc
        from q (turn rate omega, time T)."""
        if self._compiled:
            return self.chk.arc_valid(q, omega, T, c0, c1)
        self.chk.motion_checks += 1
        rob = self.robot
        q = np.asarray(q, float)
        if not rob.tip_arc_in_bounds(q[None], np.array([omega]), np.array([T]), self.scene.bounds)[0]:
            return False
        speed = rob.v + rob.rho * abs(omega)
        c0 = self.clearance(q) if c0 is None else c0
        if c0 <= self.eps:
            return False
        if c0 - self.eps >= speed * T:
            return True
        c1 = self.clearance(rob.propagate1(q, omega, T)) if c1 is None else c1
        return self.chk.cover(lambda t: rob.propagate1(q, omega, t * T), speed * T, c0, c1)


def merge_controls(idx, durations) -> tuple[list[int], list[float]]:
    """Join consecutive segments with the same turn rate (fewer, longer arcs; same path)."""
    I, D = [], []
    for i, d in zip(idx, durations):
        if d <= 0:
            continue
        if I and I[-1] == i:
            D[-1] += float(d)
        else:
            I.append(int(i)); D.append(float(d))
    return I, D


def control_result(name: str, problem, idx, durations, stats: dict, graph=None):
    """A needle Result from turn-rate indices and durations: states re-integrated exactly from
    the start, controls [u_phi, u_omega], arc length and the number of control switches."""
    from .base import Result
    robot: Needle = problem.robot
    I, D = merge_controls(idx, durations)
    U = np.array([[robot.speed, robot.turn_rates[i]] for i in I], float).reshape(-1, 2)
    D = np.array(D, float)
    Q = robot.rollout(problem.start, U, D)
    stats = dict(stats)
    stats["switches"] = int(max(0, len(I) - 1))
    stats["segments"] = len(I)
    return Result(planner=name, success=True, states=Q, controls=U, durations=D, stats=stats, graph=graph)


def goal_disc_blocked(problem) -> str | None:
    """Why no tip can ever reach the goal disc (it lies inside one obstacle, or entirely outside
    the bounds), or None."""
    from ..geometry import point_polygon_signed_distance
    c, tol = np.asarray(problem.goal.position, float), float(problem.goal.tolerance)
    for P, name in zip(problem.scene.obstacles, problem.scene.part_names):
        if point_polygon_signed_distance(c[None], P)[0][0] < -tol:
            return f"the goal disc lies inside obstacle {name!r}: unreachable"
    (x0, x1), (y0, y1) = problem.scene.bounds
    if math.hypot(max(x0 - c[0], 0, c[0] - x1), max(y0 - c[1], 0, c[1] - y1)) > tol:
        return "the goal disc lies outside the workspace: unreachable"
    return None
