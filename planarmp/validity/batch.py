"""Batch validity checker: thousands of states, edges or needle arcs per call.

States, straight motions and arcs are one compiled call each (`batch_kernels`, which loops the
per-state and per-motion kernels of `kernels`).  Motion checks are certified by conservative
advancement over clearance ("bisection cover"): a state with clearance c certifies every state
of the same edge within (c - eps) / M of it, where M (the robot's sweep bound) bounds how far any
body point travels over the whole edge.  `certify` is the same cover in numpy for any state
function, each round evaluating the midpoints of all uncovered gaps of all edges in one call
(the tests' second implementation, and the fixed-resolution method).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

from .. import geometry as geo
from ..spaces.base import Robot
from ..spaces.body import kernel_body
from . import batch_kernels as _k
from .kernels import MAX_EVALS
from .primitives import pack_scene
from .reference import ReferenceChecker

if TYPE_CHECKING:  # scenes hold validity checkers; validity only needs their type
    from ..scenario.scene import Scene


CHUNK = 4096


class BatchChecker:
    """Validity of states and motions of `robot` in `scene`, vectorised.

    `eps` (workspace units) is the clearance below which a motion counts as touching; default
    1e-6 of the workspace size.  `method` is "advance" (conservative advancement, exact) or
    "resolution" (fixed steps of at most `resolution` of body travel, each state needing
    clearance > resolution / 2, also sound).
    """

    def __init__(self, robot: Robot, scene: Scene, *, method: str = "advance",
                 resolution: float | None = None, eps: float | None = None, max_rounds: int = 4000):
        if method not in ("advance", "resolution"):
            raise ValueError(f"unknown motion-check method {method!r}")
        self.robot, self.scene = robot, scene
        self.obstacles = geo.ObstacleSet.from_polygons(scene.obstacles)
        #: the scene as the compiled kernels read it (shared with the compiled tree planners)
        self.packed = pack_scene(scene)
        self._bounds, self._G = self.packed.bounds, self.packed.G
        self._local = None if robot.body_kind == "segments" else kernel_body(robot)
        self.method = method
        self.resolution = float(resolution if resolution is not None else 0.005 * scene.size)
        self.eps = float(eps if eps is not None else 1e-6 * scene.size)
        self.max_rounds = max_rounds
        self.state_checks = 0  # states whose validity or clearance was evaluated
        self.motion_checks = 0  # edges checked

    # ---- states ----------------------------------------------------------------------------
    def valid_mask(self, Q) -> np.ndarray:
        """(m,) True where the state is inside the bounds and touches no obstacle (one compiled
        call; `valid_mask_numpy` is the same test in numpy)."""
        Q = np.ascontiguousarray(np.atleast_2d(np.asarray(Q, float)))
        self.state_checks += len(Q)
        r, ob = self.robot, self.obstacles
        out = np.empty(len(Q), bool)
        if r.body_kind == "segments":
            _k.arm_valid_mask(Q, r.base, r.lengths, r.self_collision, self._bounds, self._G, ob.K, ob.lo, ob.hi, out)
        else:
            _k.poly_valid_mask(Q, self._local, bool(r.walls_in_clearance), self._bounds, self._G, ob.K, ob.lo, ob.hi,
                               out)
        return out

    def valid_mask_numpy(self, Q) -> np.ndarray:
        """`valid_mask` with geometry.py's numpy kernels (the reference the tests compare with)."""
        return ReferenceChecker(self.robot, self.scene, self.obstacles).valid_mask(Q)

    def is_valid(self, q) -> bool:
        return bool(self.valid_mask(np.asarray(q, float)[None])[0])

    def clearance(self, Q) -> np.ndarray:
        """(m,) distance from the body to the nearest obstacle or wall; <= 0 when invalid.

        For robots with `walls_in_clearance` False (the needle) the walls only decide validity
        (clearance 0 when out of bounds); motions check the tip path against the bounds exactly.
        """
        return self.clearance_parts(Q).min(-1)

    def clearance_parts(self, Q) -> np.ndarray:
        """(m, parts) clearance of each body part (arm: per link, with its far joint's walls)."""
        Q = np.atleast_2d(np.asarray(Q, float))
        self.state_checks += len(Q)
        ob, r = self.obstacles, self.robot
        Q = np.ascontiguousarray(Q)
        if r.body_kind == "segments":
            out = np.empty((len(Q), r.dim))
            _k.arm_clearance_parts(Q, r.base, r.lengths, r.self_collision, self._bounds, self._G, ob.K, ob.lo, ob.hi,
                                   out)
            return out
        out = np.empty(len(Q))
        _k.poly_clearances(Q, self._local, bool(r.walls_in_clearance), self._bounds, self._G, ob.K, ob.lo, ob.hi, out)
        return out[:, None]

    # ---- motions ---------------------------------------------------------------------------
    def motions_valid(self, A, B) -> np.ndarray:
        """(E,) certified validity of the motions A[i] -> B[i]: straight (shortest-arc), or for a
        car-like car along its shortest Dubins / Reeds-Shepp curve."""
        A = np.ascontiguousarray(np.atleast_2d(np.asarray(A, float)))
        B = np.ascontiguousarray(np.atleast_2d(np.asarray(B, float)))
        if self.method == "resolution":
            return self.certify(lambda e, t: self.robot.interpolate(A[e], B[e], t), self.robot.sweep_parts(A, B))
        # conservative advancement: the compiled per-motion certificate, one compiled call for all
        r, ob = self.robot, self.obstacles
        out = np.empty(len(A), bool)
        cnt = np.zeros(2, np.int64)
        if r.body_kind == "segments":
            _k.arm_motions(A, B, r.base, r.lengths, r.self_collision, self._bounds, self._G, ob.K, ob.lo, ob.hi,
                           np.ascontiguousarray(r.lever_parts, float), self.eps, MAX_EVALS, out, cnt)
        elif getattr(r, "curve_kind", None) is not None:  # a car-like car follows its curves
            _k.curve_motions(A, B, int(r.curve_kind), float(r.turning_radius), float(r.rho), self._local,
                             self._bounds, self._G, ob.K, ob.lo, ob.hi, self.eps, MAX_EVALS, out, cnt)
        else:
            _k.poly_motions(A, B, float(r.rho), self._local, bool(r.walls_in_clearance), self._bounds, self._G, ob.K,
                            ob.lo, ob.hi, self.eps, MAX_EVALS, out, cnt)
        self.state_checks += int(cnt[0])
        self.motion_checks += int(cnt[1])
        return out

    def arcs_valid(self, S, omega, T) -> np.ndarray:
        """Needle: (E,) certified validity of the arcs from tip states S at turn rates omega for
        times T: the tip stays in the bounds (exact), the body touches nothing (bisection cover)."""
        r, ob = self.robot, self.obstacles
        S = np.ascontiguousarray(np.atleast_2d(np.asarray(S, float)))
        # copies: a broadcast view is read-only, and numba compiles read-only arrays apart
        omega = np.array(np.broadcast_to(np.asarray(omega, float), (len(S),)))
        T = np.array(np.broadcast_to(np.asarray(T, float), (len(S),)))
        out = np.empty(len(S), bool)
        cnt = np.zeros(2, np.int64)
        _k.needle_arcs(S, omega, T, float(r.v), float(r.rho), self._local, self._bounds, self._G, ob.K, ob.lo, ob.hi,
                       self.eps, MAX_EVALS, out, cnt)
        self.state_checks += int(cnt[0])
        self.motion_checks += int(cnt[1])
        return out

    def motion_valid(self, a, b) -> bool:
        return bool(self.motions_valid(np.asarray(a, float)[None], np.asarray(b, float)[None])[0])

    def path_valid(self, Q) -> bool:
        Q = np.atleast_2d(np.asarray(Q, float))
        if len(Q) == 0 or not self.valid_mask(Q).all():
            return False
        return len(Q) == 1 or bool(self.motions_valid(Q[:-1], Q[1:]).all())

    def certify(self, state_at: Callable[[np.ndarray, np.ndarray], np.ndarray], M: np.ndarray) -> np.ndarray:
        """Certify E motions given `state_at(edge_index, t)` for t in [0, 1] and per-part sweep
        bounds M (E, parts) (or (E,) for one part)."""
        M = np.asarray(M, float)
        if M.ndim == 1:
            M = M[:, None]
        E = len(M)
        self.motion_checks += E
        if E == 0:
            return np.zeros(0, bool)
        if self.method == "resolution":
            return self._fixed_steps(state_at, M.max(1))
        eps = self.eps
        safe = np.where(M > 0, M, 1.0)

        def radius(C, e):  # fraction of edge e certified around a state with part clearances C
            return np.where(M[e] > 0, (C - eps) / safe[e], np.inf).min(1)

        idx = np.arange(E)
        C0 = self.clearance_parts(state_at(idx, np.zeros(E)))
        C1 = self.clearance_parts(state_at(idx, np.ones(E)))
        ok = (C0.min(1) > eps) & (C1.min(1) > eps)
        lo = radius(C0, idx)
        hi = 1.0 - radius(C1, idx)
        pend = ok & (lo < hi)
        e, lo, hi = idx[pend], lo[pend], hi[pend]
        rounds = 0
        while len(e):
            rounds += 1
            if rounds > self.max_rounds:
                ok[e] = False  # could not certify within the budget: reject (conservative)
                break
            t = 0.5 * (lo + hi)
            C = self.clearance_parts(state_at(e, t))
            bad = C.min(1) <= eps
            ok[e[bad]] = False
            r = radius(C, e)
            keep = ok[e]
            left = keep & (lo < t - r)
            right = keep & (t + r < hi)
            e = np.concatenate([e[left], e[right]])
            lo, hi = np.concatenate([lo[left], (t + r)[right]]), np.concatenate([(t - r)[left], hi[right]])
        return ok

    def _fixed_steps(self, state_at, M):
        E = len(M)
        n = np.maximum(1, np.ceil(M / self.resolution)).astype(int)
        ok = np.ones(E, bool)
        e = np.repeat(np.arange(E), n + 1)
        t = (np.arange(len(e)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)) / np.repeat(n, n + 1)
        for i in range(0, len(e), 8 * CHUNK):
            ee, tt = e[i:i + 8 * CHUNK], t[i:i + 8 * CHUNK]
            ok[ee[self.clearance(state_at(ee, tt)) <= self.resolution / 2]] = False
        return ok
