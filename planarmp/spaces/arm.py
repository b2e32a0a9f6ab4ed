"""n-link planar serial arm: relative joint angles in SO(2)^n, line-segment links."""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import IKError
from .base import TWO_PI, Robot, wrap


class Arm(Robot):
    """Planar arm with links of `link_lengths` (workspace units) from `base`.

    Joint 1 is measured from +x, joint i from link i-1 (relative angles, radians).  With
    `self_collision`, two links that are not neighbours may not touch (as OMPL's kinematic
    chain); neighbours share their joint and may fold over each other.
    The metric is the L1 sum of wrapped joint differences, the same as OMPL's compound of
    SO2 spaces with unit weights, so hand-written and OMPL planners measure paths alike.
    """

    kind = "arm"
    body_kind = "segments"
    metric_unit = "rad (joint-space L1)"

    def __init__(self, link_lengths, base=(0.0, 0.0), self_collision: bool = False):
        L = np.asarray(link_lengths, dtype=float)
        if L.ndim != 1 or len(L) < 2:
            raise ValueError("an arm needs at least 2 links")
        if not np.all(np.isfinite(L)) or np.any(L <= 0):
            raise ValueError("link lengths must be positive and finite")
        self.lengths = L
        self.base = np.asarray(base, dtype=float)
        self.self_collision = bool(self_collision)
        self.dim = len(L)
        self.angular = np.ones(self.dim, bool)
        self.metric_weights, self.metric_p = np.ones(self.dim), 1
        #: lever arm of joint k: the reach beyond it, bounds the speed of every point it moves
        self.lever = np.cumsum(L[::-1])[::-1].copy()
        # lever_parts[k, i]: how far a point of link i can move per radian of joint k (k <= i):
        # at most the distance from joint k to the far end of link i
        C = np.cumsum(L)
        self.lever_parts = np.triu(np.maximum(C[None, :] - np.concatenate([[0.0], C[:-1]])[:, None], 0.0))

    def extent(self, bounds) -> float:
        return self.dim * float(np.pi)  # every joint half a turn

    @property
    def reach(self) -> float:
        return float(self.lengths.sum())

    @property
    def min_reach(self) -> float:
        return float(max(0.0, 2 * self.lengths.max() - self.lengths.sum()))

    # ---- kinematics ---------------------------------------------------------------------------
    def joints(self, Q: np.ndarray) -> np.ndarray:
        """Joint positions (m, n+1, 2): base, joint 2, ..., end effector."""
        Q = np.atleast_2d(np.asarray(Q, float))
        th = np.cumsum(Q, axis=1)
        steps = np.stack([self.lengths * np.cos(th), self.lengths * np.sin(th)], axis=-1)
        P = np.concatenate([np.zeros((len(Q), 1, 2)), np.cumsum(steps, axis=1)], axis=1)
        return P + self.base

    def end_effector(self, Q: np.ndarray) -> np.ndarray:
        return self.joints(Q)[:, -1]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d(end effector)/dq, shape (2, n), for one configuration."""
        return _jacobian_at(self.joints(q)[0])

    def ik(self, target, is_valid: Callable[[np.ndarray], bool], rng: np.random.Generator,
           restarts: int = 200, iters: int = 200, tol: float = 1e-9) -> np.ndarray:
        """Jacobian pseudo-inverse IK with random restarts; returns a valid configuration.

        Each restart starts from a uniform random configuration and iterates
        dq = J^+ (target - fk(q)), with the step capped at 0.5 rad per joint.  The first
        converged configuration that `is_valid` accepts is returned.
        """
        target = np.asarray(target, float)
        dist = float(np.hypot(*(target - self.base)))
        if dist > self.reach + 1e-9:
            raise IKError(f"target {target.tolist()} is out of reach: {dist:.4g} from the base, "
                          f"the arm reaches {self.reach:.4g}")
        if dist < self.min_reach - 1e-9:
            raise IKError(f"target {target.tolist()} is too close to the base: {dist:.4g} < "
                          f"minimum reach {self.min_reach:.4g}")
        scale = max(self.reach, 1e-9)
        converged = 0
        for _ in range(restarts):
            q = rng.uniform(-np.pi, np.pi, self.dim)
            for _ in range(iters):
                P = self.joints(q)[0]  # one forward pass for the error and the Jacobian
                e = target - P[-1]
                if np.hypot(*e) < tol * scale:
                    break
                dq = _pinv_2xn(_jacobian_at(P)) @ e
                mx = np.abs(dq).max()
                if mx > 0.5:
                    dq *= 0.5 / mx
                q = wrap(q + dq)
            else:
                continue
            converged += 1
            if is_valid(q):
                return q
        if converged == 0:
            raise IKError(f"inverse kinematics did not converge to {target.tolist()} "
                          f"in {restarts} restarts")
        raise IKError(f"every IK solution for {target.tolist()} ({converged} found) is in collision "
                      "or leaves the workspace")

    # ---- Robot interface -----------------------------------------------------------------------
    def distance(self, A, B):
        return np.abs(self.difference(A, B)).sum(-1)

    def sample(self, rng, m, bounds):
        return rng.uniform(-np.pi, np.pi, (m, self.dim))

    def kdtree_coords(self, Q, bounds):
        return (wrap(Q) + np.pi) % TWO_PI, np.full(self.dim, TWO_PI), 1.0

    def body(self, Q):
        P = self.joints(Q)
        return np.stack([P[:, :-1], P[:, 1:]], axis=2)  # (m, n, 2, 2)

    def bound_points(self, Q):
        return self.joints(Q)[:, 1:]  # the base is fixed (checked once when the scene loads)

    def sweep_bound(self, A, B):
        return np.abs(self.difference(A, B)) @ self.lever

    def sweep_parts(self, A, B):
        # A point of link i moves at most sum_{k<=i} |dq_k| * (L_k + ... + L_i).
        return np.abs(self.difference(A, B)) @ self.lever_parts

    def describe(self):
        d = {"type": "arm", "base": self.base.tolist(), "link_lengths": self.lengths.tolist()}
        if self.self_collision:
            d["self_collision"] = True
        return d


def _jacobian_at(P: np.ndarray) -> np.ndarray:
    """d(end effector)/dq (2, n) from one configuration's joint positions P (n+1, 2)."""
    r = P[-1] - P[:-1]  # from each joint to the end effector
    return np.stack([-r[:, 1], r[:, 0]])


def _pinv_2xn(J: np.ndarray) -> np.ndarray:
    """The pseudo-inverse of a 2 x n Jacobian: J^T (J J^T)^-1 where J has full row rank (a 2 x 2
    solve, a tenth of an SVD's time), numpy's SVD-based pinv where it is near-singular (the arm
    stretched out or folded onto a line)."""
    a, b, d = J[0] @ J[0], J[0] @ J[1], J[1] @ J[1]
    det = a * d - b * b
    if det <= 1e-10 * (a + d) ** 2:
        return np.linalg.pinv(J)
    return J.T @ (np.array([[d, -b], [-b, a]]) / det)
