"""Rigid rectangular car in SE(2); the pose is the rectangle's centre."""
from __future__ import annotations

import numpy as np

from .base import Robot, SE2Metric


class Car(SE2Metric, Robot):
    """Rectangle `length` (along the heading) x `width`.

    Metric: sqrt(dx^2 + dy^2 + (rho dtheta)^2) with rho the half-diagonal, so a unit of
    heading costs about what it moves the corners.
    """

    kind = "car"
    body_kind = "polygon"
    dim = 3
    angular = np.array([False, False, True])

    def __init__(self, length: float, width: float):
        if not (np.isfinite(length) and np.isfinite(width)) or length <= 0 or width <= 0:
            raise ValueError("car length and width must be positive and finite")
        self.length, self.width = float(length), float(width)
        hl, hw = self.length / 2, self.width / 2
        #: corners in the body frame, CCW: front-right, front-left, rear-left, rear-right
        self.local_corners = np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
        self.rho = float(np.hypot(hl, hw))
        self.metric_weights, self.metric_p = np.array([1.0, 1.0, self.rho]), 2

    def points_at(self, Q: np.ndarray, local: np.ndarray) -> np.ndarray:
        """World positions (m, p, 2) of body-frame points `local` (p, 2) at poses Q (m, 3)."""
        Q = np.atleast_2d(np.asarray(Q, float))
        c, s = np.cos(Q[:, 2])[:, None], np.sin(Q[:, 2])[:, None]
        x = Q[:, :1] + c * local[:, 0] - s * local[:, 1]
        y = Q[:, 1:2] + s * local[:, 0] + c * local[:, 1]
        return np.stack([x, y], axis=-1)

    def corners(self, Q):
        return self.points_at(Q, self.local_corners)

    def point_jacobians(self, q: np.ndarray, local: np.ndarray) -> np.ndarray:
        """d(world point)/d(x, y, theta) for body-frame points `local` (p, 2): (p, 2, 3)."""
        c, s = np.cos(q[2]), np.sin(q[2])
        J = np.zeros((len(local), 2, 3))
        J[:, 0, 0] = 1.0
        J[:, 1, 1] = 1.0
        J[:, 0, 2] = -s * local[:, 0] - c * local[:, 1]
        J[:, 1, 2] = c * local[:, 0] - s * local[:, 1]
        return J

    @property
    def local_polygon(self) -> np.ndarray:
        """The body polygon (k, 2), CCW, in the pose's frame."""
        return self.local_corners

    def body(self, Q):
        return self.corners(Q)

    def bound_points(self, Q):
        return self.corners(Q)

    def sweep_bound(self, A, B):
        D = self.difference(A, B)
        return np.hypot(D[..., 0], D[..., 1]) + self.rho * np.abs(D[..., 2])

    def describe(self):
        return {"type": "car", "length": self.length, "width": self.width}
