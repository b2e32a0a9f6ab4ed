"""What every robot offers: configuration sampling, metric, interpolation and its body geometry.

Robots know nothing about obstacles.  The validity checkers combine a robot's body with a scene.
Batches are numpy arrays of shape (m, dim); angles are radians wrapped to [-pi, pi).
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

TWO_PI = 2.0 * np.pi


def wrap(a):
    """Wrap angles to [-pi, pi).  An angle already in range is returned unchanged, bit for bit:
    (a + pi) % 2 pi - pi would move it by an ulp, and a Reeds-Shepp curve between two poses
    can switch to another shortest word (of equal length, another motion) on such a change."""
    a = np.asarray(a, dtype=float)
    out = np.where((a >= -np.pi) & (a < np.pi), a, (a + np.pi) % TWO_PI - np.pi)
    return out[()] if out.ndim == 0 else out


class Robot(ABC):
    """A planar robot with a geometric configuration space."""

    kind: str  # "arm", "car", "needle"
    dim: int
    #: bool mask of the configuration coordinates that are angles (wrap around)
    angular: np.ndarray
    #: "segments" (arm links) or "polygon" (car, needle)
    body_kind: str
    #: whether the bound points' distance to the walls enters the clearance.  False for the
    #: needle, whose tip starts on the boundary: its tip path is checked against the bounds
    #: exactly instead (a straight tip path, or an arc, inside a box).
    walls_in_clearance: bool = True

    # ---- configuration space -------------------------------------------------------------
    def difference(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """B - A with angles taken the shortest way round."""
        D = np.asarray(B, float) - np.asarray(A, float)
        if self.angular.any():
            D = D.copy()
            D[..., self.angular] = wrap(D[..., self.angular])
        return D

    def interpolate(self, A: np.ndarray, B: np.ndarray, t) -> np.ndarray:
        """States at fraction t along the straight (shortest-arc) line A -> B."""
        t = np.asarray(t, float)
        Q = np.asarray(A, float) + (t[..., None] if t.ndim else t) * self.difference(A, B)
        return self.normalize(Q)

    def normalize(self, Q: np.ndarray) -> np.ndarray:
        Q = np.array(Q, dtype=float, copy=True)
        if self.angular.any():
            Q[..., self.angular] = wrap(Q[..., self.angular])
        return Q

    @abstractmethod
    def distance(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """The planning metric between configurations (broadcasting)."""

    def path_length(self, Q: np.ndarray) -> float:
        Q = np.asarray(Q, float)
        if len(Q) < 2:
            return 0.0
        return float(self.distance(Q[:-1], Q[1:]).sum())

    #: (weights per coordinate, p) of the metric, for the compiled nearest-neighbour scan
    metric_weights: np.ndarray
    metric_p: int = 2

    def nearest(self, T: np.ndarray, n: int, q: np.ndarray) -> int:
        """Index of the state among T[:n] nearest to q under `distance`."""
        from .metric_kernels import nearest
        return int(nearest(T, n, np.asarray(q, float), self.angular, self.metric_weights, self.metric_p))

    @abstractmethod
    def sample(self, rng: np.random.Generator, m: int, bounds) -> np.ndarray:
        """m uniform configurations (not checked for validity)."""

    @abstractmethod
    def kdtree_coords(self, Q: np.ndarray, bounds) -> tuple[np.ndarray, np.ndarray | None, float]:
        """Coordinates, boxsize and Minkowski p such that cKDTree distances equal `distance`."""

    # ---- body ------------------------------------------------------------------------------
    @abstractmethod
    def body(self, Q: np.ndarray) -> np.ndarray:
        """Workspace geometry at m configurations: segments (m, n, 2, 2) or polygons (m, k, 2)."""

    @abstractmethod
    def bound_points(self, Q: np.ndarray) -> np.ndarray:
        """Points (m, p, 2) that must lie inside the workspace bounds for a state to be valid."""

    @abstractmethod
    def sweep_bound(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Upper bound (m,) on how far any body point (and bound point) travels along A -> B.

        Moving a fraction dt of the edge moves no point farther than dt * sweep_bound: the
        certificate that conservative advancement relies on.
        """

    def sweep_parts(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Sweep bound per body part (m, parts), matching the checker's per-part clearances.
        One part by default; the arm has one per link (proximal links sweep less)."""
        return self.sweep_bound(A, B)[..., None]

    #: the metric's unit, for messages ("rad" where the metric sums joint angles)
    metric_unit: str = "workspace units"

    @property
    def metric_in_radians(self) -> bool:
        """Whether the metric measures angles (then steps and tolerances may be given in degrees)."""
        return self.metric_unit.startswith("rad")

    def extent(self, bounds) -> float:
        """The largest distance between two configurations in the metric (as OMPL's
        `getMaximumExtent`): what default steps and ranges are fractions of."""
        (x0, x1), (y0, y1) = bounds
        return float(np.hypot(x1 - x0, y1 - y0) + self.rho * np.pi)

    @abstractmethod
    def describe(self) -> dict:
        """Parameters as plain data (for JSON and figure titles)."""


class SE2Metric:
    """Metric, sampling and k-d tree coordinates shared by the SE(2) robots (car, needle):
    sqrt(dx^2 + dy^2 + (rho dtheta)^2), with `rho` set by the robot."""

    rho: float

    def distance(self, A, B):
        D = self.difference(A, B)
        return np.sqrt(D[..., 0] ** 2 + D[..., 1] ** 2 + (self.rho * D[..., 2]) ** 2)

    def sample(self, rng, m, bounds):
        (x0, x1), (y0, y1) = bounds
        return np.column_stack([rng.uniform(x0, x1, m), rng.uniform(y0, y1, m), rng.uniform(-np.pi, np.pi, m)])

    def kdtree_coords(self, Q, bounds):
        (x0, x1), (y0, y1) = bounds
        X = np.column_stack([Q[:, 0] - x0, Q[:, 1] - y0, self.rho * ((wrap(Q[:, 2]) + np.pi) % TWO_PI)])
        # Box sides of twice the extent make the x and y wrap-around unreachable.
        box = np.array([2 * (x1 - x0) + 1, 2 * (y1 - y0) + 1, self.rho * TWO_PI])
        return np.clip(X, 0, np.nextafter(box, 0)), box, 2.0
