"""What an optimising planner minimises: path length, clearance, or both.

Every objective is an integral along the path of a rate per unit of the robot's metric,

    J = integral of  w_len + w_clear / (c(q) + c0)  ds,

c(q) the body's clearance (scene units), c0 a small offset that keeps the rate finite at
contact.  `length` (w_len 1, w_clear 0) is the path length; `clearance` (w_len 0, w_clear 1) is
the inverse clearance integrated along the path (OMPL's tutorial clearance objective: wide
berths, and no free detours, since every metre still costs); `length+clearance` adds the
clearance term with weight `clearance_weight` (scene units: where the clearance equals the
weight, a metre costs twice what it costs far away; 0 picks 0.05 of the scene's size).  Any
clearance is at most half the scene's diagonal, so every motion of metric length d costs at
least d * `min_rate`: the lower bound the informed set and AORRTC's cost bounds use.

Costs are evaluated densely (`path_cost`): each motion cut into pieces of at most `resolution`
in the metric, the rate averaged over each piece's ends.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import PlannerError
from .base import Param, Problem

NAMES = ("length", "clearance", "length+clearance")
PARAMS = (Param("objective", str, "length", "what to minimise: length (the robot's metric), clearance (the inverse "
                                            "clearance integrated along the path) or length+clearance",
                choices=NAMES),
          Param("clearance_weight", float, 0.0, "length+clearance: the clearance term's weight in scene units "
                                                "(0: 0.05 of the scene's size)", lo=0, hi=1e9))
#: pieces a motion is cut into at most when its cost is evaluated
MAX_PIECES = 64


@dataclass(frozen=True)
class Objective:
    """J = integral of w_len + w_clear / (clearance + offset) over the path's metric length."""

    name: str
    w_len: float
    w_clear: float
    offset: float
    top: float
    resolution: float

    @classmethod
    def of(cls, problem: Problem, name: str = "length", clearance_weight: float = 0.0,
           resolution: float | None = None) -> Objective:
        """The objective `name` for this problem's scene (weights from its size)."""
        if name not in NAMES:
            raise PlannerError(f"unknown objective {name!r} (known: {', '.join(NAMES)})")
        if name != "length" and problem.robot.kind not in ("arm", "car"):
            raise PlannerError(f"objective {name!r}: only the arm and the holonomic car have it (a "
                               f"{problem.robot.kind}'s motions are curves; its objective is length)")
        (x0, x1), (y0, y1) = problem.scene.bounds
        size = max(x1 - x0, y1 - y0)
        w_len, w_clear = {"length": (1.0, 0.0), "clearance": (0.0, 1.0),
                          "length+clearance": (1.0, clearance_weight or 0.05 * size)}[name]
        res = resolution or 0.02 * problem.robot.extent(problem.scene.bounds)
        return cls(name, w_len, w_clear, 1e-3 * size, 0.5 * math.hypot(x1 - x0, y1 - y0), float(res))

    @property
    def uses_clearance(self) -> bool:
        return self.w_clear > 0

    @property
    def min_rate(self) -> float:
        """The least cost of one metric unit of motion anywhere in the scene."""
        return self.w_len + self.w_clear / (self.top + self.offset)

    def rate(self, clearance) -> np.ndarray:
        """Cost per metric unit at these clearances (a colliding state's clearance counts as 0)."""
        return self.w_len + self.w_clear / (np.maximum(clearance, 0.0) + self.offset)

    def motion_costs(self, problem: Problem, A: np.ndarray, B: np.ndarray, checker=None) -> np.ndarray:
        """(m,) cost of the straight motions A[i] -> B[i], evaluated densely."""
        robot = problem.robot
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        d = robot.distance(A, B)
        if not self.uses_clearance or len(A) == 0:
            return self.w_len * d
        k = int(np.clip(np.ceil(d.max() / self.resolution), 1, MAX_PIECES))
        t = np.linspace(0.0, 1.0, k + 1)
        S = robot.interpolate(A[:, None, :], B[:, None, :], np.broadcast_to(t, (len(A), k + 1)))
        chk = checker if checker is not None else _cost_checker(problem)
        r = self.rate(chk.clearance(S.reshape(-1, robot.dim))).reshape(len(A), k + 1)
        return d * 0.5 * (r[:, :-1] + r[:, 1:]).mean(1)

    def path_cost(self, problem: Problem, Q: np.ndarray) -> float:
        """J of the path Q (k, dim)."""
        Q = np.asarray(Q, float)
        if len(Q) < 2:
            return 0.0
        return float(self.motion_costs(problem, Q[:-1], Q[1:]).sum())


def _cost_checker(problem: Problem):
    """A batch checker of the problem's own, kept on it: cost evaluations are not the planner's
    collision checks and stay out of its counts."""
    chk = getattr(problem, "_cost_checker", None)
    if chk is None:
        from ..validity.batch import BatchChecker
        chk = BatchChecker(problem.robot, problem.scene)
        problem._cost_checker = chk
    return chk
