"""Compiled validity for one state or one motion at a time: what OMPL's callbacks call.

`StateChecker` offers the interface that `FclChecker` offers (`is_valid`, `clearance`,
certified `motion_valid`, and for the needle `arc_valid` and `propagate`), each one compiled
call with preallocated work arrays, counting what it evaluates in one place:
`state_checks` (every state whose validity or clearance was evaluated, including those inside
motion checks) and `motion_checks` (motions and arcs).  It agrees with the batch checker
(`BatchChecker`) and with FCL (tests).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..jit.compiled import direct
from ..spaces import Arm, Car, Needle
from ..spaces.base import Robot
from ..spaces.body import kernel_body
from . import kernels
from .kernels import MAX_EVALS
from .primitives import pack_scene

if TYPE_CHECKING:  # scenes hold validity checkers; validity only needs their type
    from ..scenario.scene import Scene

_STACK = 4096
_s = direct(kernels)  # the OMPL callbacks' kernels, called as directly as Python can


class StateChecker:
    """Single-state and single-motion validity of `robot` in `scene`, compiled.

    `eps` (workspace units): a motion whose clearance drops to eps counts as touching; default
    1e-6 of the workspace size, as in the batch and FCL checkers.
    """

    def __init__(self, robot: Robot, scene: Scene, eps: float | None = None, max_evals: int = MAX_EVALS):
        self.robot, self.scene = robot, scene
        self.eps = float(eps if eps is not None else 1e-6 * scene.size)
        self.max_evals = int(max_evals)
        self._bounds, self._V, self._K, self._lo, self._hi = pack_scene(scene)
        self._cnt = np.zeros(2, np.int64)
        self._stack = np.empty((_STACK, 2))
        if isinstance(robot, Arm):
            self._P = np.empty((robot.dim + 1, 2))
            self._parts = np.empty(robot.dim)
            self._W = np.empty((3, robot.dim))
            self._base, self._L = np.asarray(robot.base, float), np.asarray(robot.lengths, float)
            self._sc = bool(robot.self_collision)
            self._arm = (self._base, self._L, self._sc)  # the arm kernels' robot arguments
            self._lever = np.ascontiguousarray(robot.lever_parts, float)
        elif isinstance(robot, (Car, Needle)):
            self._local = kernel_body(robot)
            self._P = np.empty_like(self._local)
            self._walls = bool(robot.walls_in_clearance)
            self._rho = float(robot.rho)
        else:
            raise TypeError(f"no compiled checker for {type(robot).__name__}")
        self.kind = robot.kind
        #: car-like cars: motions follow their curves (0 Dubins, 1 Reeds-Shepp; -1: straight)
        self._curve = int(getattr(robot, "curve_kind", -1))
        self._R = float(getattr(robot, "turning_radius", 0.0))

    # ---- counters ------------------------------------------------------------------------------
    @property
    def state_checks(self) -> int:
        return int(self._cnt[0])

    @property
    def motion_checks(self) -> int:
        return int(self._cnt[1])

    def polygon_kernel_args(self) -> tuple:
        """The compiled polygon kernels' scene and robot arguments, for a compiled planner loop
        that checks on this checker's counters: (rho, local, walls, bounds, V, K, lo, hi, eps,
        max_evals, P, stack, cnt).  Rigid polygons moving in straight lines only."""
        if self.kind != "car" or self._curve >= 0:
            raise TypeError(f"polygon kernel arguments are for the car, not the {self.kind}")
        return (self._rho, self._local, self._walls, self._bounds, self._V, self._K, self._lo, self._hi, self.eps,
                self.max_evals, self._P, self._stack, self._cnt)

    def needle_args(self) -> tuple:
        """The needle's arc kernel arguments for a compiled planner loop that checks on this
        checker's counters: (v, rho, local, bounds, V, K, lo, hi, eps, max_evals, P, stack, cnt)."""
        if self.kind != "needle":
            raise TypeError(f"needle kernel arguments are for the needle, not the {self.kind}")
        return (float(self.robot.v), self._rho, self._local, self._bounds, self._V, self._K, self._lo, self._hi,
                self.eps, self.max_evals, self._P, self._stack, self._cnt)

    def curve_args(self) -> tuple:
        """The curve motion kernel's arguments for a compiled planner loop that checks on this
        checker's counters: (ckind, R, rho, local, bounds, V, K, lo, hi, eps, max_evals, P,
        stack, cnt)."""
        if self._curve < 0:
            raise TypeError(f"curve kernel arguments are for a car-like car, not the {self.kind}")
        return (self._curve, self._R, self._rho, self._local, self._bounds, self._V, self._K, self._lo, self._hi,
                self.eps, self.max_evals, self._P, self._stack, self._cnt)

    # ---- states --------------------------------------------------------------------------------
    def is_valid(self, q) -> bool:
        """Inside the bounds and touching no obstacle."""
        q = np.asarray(q, float)
        if self.kind == "arm":
            return _s.arm_valid(q, *self._arm, self._bounds, self._V, self._K, self._lo, self._hi,
                                self._P, self._cnt)
        return _s.poly_valid(q, self._local, self._walls, self._bounds, self._V, self._K, self._lo, self._hi,
                             self._P, self._cnt)

    def clearance(self, q, cap: float = np.inf) -> float:
        """Distance from the body to the nearest obstacle or wall (at most `cap`); <= 0 when
        invalid.  The needle's walls only decide validity (its tip path is checked exactly)."""
        q = np.asarray(q, float)
        if self.kind == "arm":
            return _s.arm_clearance(q, float(cap), *self._arm, self._bounds, self._V, self._K, self._lo,
                                    self._hi, self._P, self._parts, self._cnt)
        return _s.poly_clearance(q, float(cap), self._local, self._walls, self._bounds, self._V, self._K, self._lo,
                                 self._hi, self._P, self._cnt)

    # ---- motions -------------------------------------------------------------------------------
    def motion_valid(self, a, b) -> bool:
        """Certified straight (shortest-arc) motion a -> b."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        if self.kind == "arm":
            return _s.arm_motion(a, b, *self._arm, self._bounds, self._V, self._K, self._lo, self._hi,
                                 self._lever, self.eps, self.max_evals, self._P, self._parts, self._W, self._stack,
                                 self._cnt)
        if self._curve >= 0:
            return _s.curve_motion(self._curve, a, b, self._R, self._rho, self._local, self._bounds, self._V, self._K,
                                   self._lo, self._hi, self.eps, self.max_evals, self._P, self._stack, self._cnt)
        return _s.poly_motion(a, b, self._rho, self._local, self._walls, self._bounds, self._V, self._K, self._lo,
                              self._hi, self.eps, self.max_evals, self._P, self._stack, self._cnt)

    def arc_valid(self, q, omega: float, T: float, c0: float | None = None, c1: float | None = None) -> bool:
        """Needle: certified arc from tip state q at turn rate omega for time T (c0, c1: known
        end clearances, if any)."""
        r: Needle = self.robot
        return _s.needle_arc(np.asarray(q, float), float(omega), float(T), -1.0 if c0 is None else float(c0),
                             -1.0 if c1 is None else float(c1), r.v, self._rho, self._local, self._bounds, self._V,
                             self._K, self._lo, self._hi, self.eps, self.max_evals, self._P, self._stack, self._cnt)

    def car_arc(self, q, curvature: float, length: float, direction: float, c0: float = -1.0,
                out: np.ndarray | None = None) -> float:
        """Car-like car: certified motion along one arc from pose q (curvature in 1/units, 0
        straight; arc length; direction +1 forward, -1 reverse).  Writes the end pose to `out`
        and returns its clearance, or -1 when the motion touches something."""
        out = np.empty(3) if out is None else out
        return _s.car_arc(np.asarray(q, float), float(curvature), float(length), float(direction), float(c0),
                          self._R, self._rho, self._local, self._bounds, self._V, self._K, self._lo, self._hi,
                          self.eps, self.max_evals, self._P, self._stack, self._cnt, out)

    def bind(self, op: str, *inputs: np.ndarray, cap: float = np.inf):
        """A no-argument callable computing `op` on the given input arrays, read when it is
        called: the cheapest call from Python (no argument conversion), for OMPL's callbacks
        that write states into fixed buffers.  op: 'is_valid' (q), 'clearance' (q; at most
        `cap`) or 'motion_valid' (a, b)."""
        for x in inputs:
            if not (isinstance(x, np.ndarray) and x.dtype == np.float64 and x.shape == (self.robot.dim,)):
                raise ValueError(f"bind: inputs must be float64 arrays of shape ({self.robot.dim},)")
        arm = self.kind == "arm"
        geo_args = (self._bounds, self._V, self._K, self._lo, self._hi)
        if op == "is_valid":
            (q,) = inputs
            f, args = ((_s.arm_valid, (q, *self._arm, *geo_args, self._P, self._cnt)) if arm else
                       (_s.poly_valid, (q, self._local, self._walls, *geo_args, self._P, self._cnt)))
        elif op == "clearance":
            (q,) = inputs
            f, args = ((_s.arm_clearance, (q, float(cap), *self._arm, *geo_args, self._P, self._parts,
                                           self._cnt)) if arm else
                       (_s.poly_clearance, (q, float(cap), self._local, self._walls, *geo_args, self._P, self._cnt)))
        elif op == "motion_valid" and self._curve >= 0:
            a, b = inputs
            f, args = _s.curve_motion, (self._curve, a, b, self._R, self._rho, self._local, *geo_args, self.eps,
                                        self.max_evals, self._P, self._stack, self._cnt)
        elif op == "motion_valid":
            a, b = inputs
            f, args = ((_s.arm_motion, (a, b, *self._arm, *geo_args, self._lever, self.eps, self.max_evals,
                                        self._P, self._parts, self._W, self._stack, self._cnt)) if arm else
                       (_s.poly_motion, (a, b, self._rho, self._local, self._walls, *geo_args, self.eps,
                                         self.max_evals, self._P, self._stack, self._cnt)))
        else:
            raise ValueError(f"bind: unknown operation {op!r}")
        return lambda: f(*args)

    def bind_propagate(self, q: np.ndarray, out: np.ndarray):
        """Needle: a callable f(omega, t) writing into `out` the exact tip state reached from
        the state in `q` (read when called) at turn rate omega after time t."""
        v, prop = self.robot.v, _s.needle_propagate
        return lambda omega, t: prop(q, omega, t, v, out)

    def propagate(self, q, omega: float, t: float, out: np.ndarray | None = None) -> np.ndarray:
        """Needle: exact tip state after time t at turn rate omega."""
        out = np.empty(3) if out is None else out
        _s.needle_propagate(np.asarray(q, float), float(omega), float(t), self.robot.v, out)
        return out
