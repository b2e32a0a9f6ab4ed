"""Rigid rectangular car in SE(2); the pose is that of a point on its long axis (`pose_point`
from the rectangle's centre: 0, the centre; a real car's rear axle lies behind it)."""
from __future__ import annotations

import numpy as np

from .base import Robot, SE2Metric


class Car(SE2Metric, Robot):
    """Rectangle `length` (along the heading) x `width`, posed by the point `pose_point` ahead
    of its centre on its long axis (workspace units, in [-length/2, length/2]).

    Metric: sqrt(dx^2 + dy^2 + (rho dtheta)^2) with rho the distance from the pose point to the
    farthest corner, so a unit of heading costs about what it moves the corners; rho also bounds
    how fast any body point moves per radian (the certified motion checks' sweep bound).
    """

    kind = "car"
    body_kind = "polygon"
    dim = 3
    angular = np.array([False, False, True])

    def __init__(self, length: float, width: float, pose_point: float = 0.0, shape=None, shapes=None):
        """A rectangle; or (`shape`) one simple polygon (k, 2), convex or not, in the pose's
        frame, x forward, the origin at the pose; or (`shapes`) a body of several simple polygons,
        possibly disjoint.  `length` and `width` are then the body's extents along and across."""
        from .body import RigidBody
        #: the body as given: one outline (`shape`), several (`shapes`), or None: the rectangle
        self.shape = self.shapes = None
        if shape is not None and shapes is not None:
            raise ValueError("give shape or shapes, not both")
        if shapes is not None and len(shapes) == 0:
            raise ValueError("shapes needs at least one polygon")
        if shape is not None or shapes is not None:
            body = RigidBody.of([shape] if shape is not None else list(shapes))
            if shape is not None:
                self.shape = body.outlines[0]
            else:
                self.shapes = list(body.outlines)
            V = body.vertices
            length, width = float(np.ptp(V[:, 0])), float(np.ptp(V[:, 1]))
            pose_point = 0.0
        if not (np.isfinite(length) and np.isfinite(width)) or length <= 0 or width <= 0:
            raise ValueError("car length and width must be positive and finite")
        self.length, self.width = float(length), float(width)
        hl, hw = self.length / 2, self.width / 2
        if not (np.isfinite(pose_point) and -hl <= pose_point <= hl):
            raise ValueError(f"pose_point must lie on the body, in [{-hl:g}, {hl:g}], got {pose_point!r}")
        self.pose_point = float(pose_point)
        front, rear = hl - self.pose_point, -hl - self.pose_point
        if self.shape is None and self.shapes is None:
            #: corners in the pose point's frame, CCW: front-right, front-left, rear-left, rear-right
            corners = np.array([[front, -hw], [front, hw], [rear, hw], [rear, -hw]])
            body = RigidBody((corners,), (corners,))
        #: the body's outlines and convex parts (what every checker tests)
        self.rigid_body = body
        #: every outline vertex in the pose's frame: the points that bound the body
        self.local_corners = body.vertices
        #: the farthest body point from the pose: bounds how fast any body point moves per radian
        self.rho = float(np.hypot(self.local_corners[:, 0], self.local_corners[:, 1]).max())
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
        """The body polygon (k, 2), CCW, in the pose's frame (a body of one convex part)."""
        if not self.rigid_body.convex:
            raise ValueError("this body has several convex parts: use rigid_body.parts")
        return self.rigid_body.parts[0]

    def body(self, Q):
        """The body polygon at poses Q (m, k, 2) (a body of one convex part; see `outlines_at`)."""
        return self.points_at(Q, self.local_polygon)

    def outlines_at(self, Q) -> list[np.ndarray]:
        """Each outline of the body at poses Q: a list of (m, k_i, 2)."""
        return [self.points_at(Q, P) for P in self.rigid_body.outlines]

    def parts_at(self, Q) -> list[np.ndarray]:
        """Each convex part of the body at poses Q: a list of (m, k_i, 2)."""
        return [self.points_at(Q, P) for P in self.rigid_body.parts]

    def bound_points(self, Q):
        return self.corners(Q)

    def sweep_bound(self, A, B):
        D = self.difference(A, B)
        return np.hypot(D[..., 0], D[..., 1]) + self.rho * np.abs(D[..., 2])

    def centre(self, Q) -> np.ndarray:
        """The rectangle's centre (m, 2) at poses Q (m, 3)."""
        Q = np.atleast_2d(np.asarray(Q, float))
        return Q[:, :2] - self.pose_point * np.stack([np.cos(Q[:, 2]), np.sin(Q[:, 2])], -1)

    def describe(self):
        if self.shape is not None or self.shapes is not None:
            return {"type": "car", **self.rigid_body.describe()}
        out = {"type": "car", "length": self.length, "width": self.width}
        if self.pose_point != 0.0:
            out["pose_point"] = self.pose_point
        return out

    def twin(self, **change):
        """The same body as another car: a holonomic `Car`, or a `CarLike` with `steering` and
        `turning_radius` (and `limits`)."""
        if "steering" in change:
            return CarLike(self.length, self.width, change["steering"], change["turning_radius"], self.pose_point,
                           limits=change.get("limits"), shape=self.shape, shapes=self.shapes)
        return Car(self.length, self.width, self.pose_point, shape=self.shape, shapes=self.shapes)


#: steering models of a car and their curve kinds (the compiled curves' `kind` argument)
STEERING = ("holonomic", "dubins", "reeds-shepp")
CURVE_KIND = {"dubins": 0, "reeds-shepp": 1}


class CarLike(Car):
    """A car that drives along its heading, never sideways: Dubins (forward only) or
    Reeds-Shepp (forward and reverse) steering with a smallest turning radius of the pose
    point (`pose_point`: a real car's rear axle).  Between two poses it follows the shortest
    curve (`spaces.curves`); the metric is that curve's length, the sweep bound its length
    times (1 + rho / R)."""

    kind = "carlike"

    def __init__(self, length: float, width: float, steering: str, turning_radius: float, pose_point: float = 0.0,
                 limits=None, shape=None, shapes=None):
        super().__init__(length, width, pose_point, shape=shape, shapes=shapes)
        #: `spaces.limits.DriveLimits` when the scenario states them (needed for trajectories)
        self.limits = limits
        if steering not in CURVE_KIND:
            raise ValueError(f"steering must be one of {', '.join(CURVE_KIND)}, got {steering!r}")
        if not (np.isfinite(turning_radius) and turning_radius > 0):
            raise ValueError("turning_radius must be positive and finite")
        self.steering, self.turning_radius = steering, float(turning_radius)
        self.curve_kind = CURVE_KIND[steering]
        self.reverses = steering == "reeds-shepp"

    def _pairs(self, A, B):
        A = np.asarray(A, float)
        B = np.asarray(B, float)
        shape = np.broadcast_shapes(A.shape, B.shape)
        # writeable C-ordered copies: a broadcast view is read-only, which numba types (and
        # compiles) apart from a plain array
        return (np.array(np.broadcast_to(A, shape).reshape(-1, 3), float, order="C"),
                np.array(np.broadcast_to(B, shape).reshape(-1, 3), float, order="C"), shape[:-1])

    def distance1(self, a, b) -> float:
        """`distance` of one pair of poses, without broadcasting (the searches' hot path)."""
        from .curves import word
        if not hasattr(self, "_buf"):
            self._buf = (np.empty(5, np.int64), np.empty(5))
        return float(word(self.curve_kind, np.asarray(a, float), np.asarray(b, float), self.turning_radius,
                          *self._buf))

    def distance(self, A, B):
        """Length of the shortest curve (broadcasting; A -> B, which differs from B -> A for Dubins)."""
        from .curves import distances
        a, b, shape = self._pairs(A, B)
        d = distances(self.curve_kind, a, b, self.turning_radius)
        return d.reshape(shape) if shape else float(d[0])

    def interpolate(self, A, B, t):
        """Poses at fraction t along the shortest curves A -> B."""
        from .curves import interpolate
        a, b, shape = self._pairs(A, B)
        T = np.ascontiguousarray(np.broadcast_to(np.asarray(t, float), shape).reshape(-1))
        out = np.empty((len(a), 3))
        interpolate(self.curve_kind, a, b, self.turning_radius, T, out)
        return out.reshape(shape + (3,))

    def sweep_bound(self, A, B):
        return self.distance(A, B) * (1.0 + self.rho / self.turning_radius)

    def extent(self, bounds) -> float:
        """Curve length: the diagonal plus a full turn, roughly the longest shortest curve."""
        (x0, x1), (y0, y1) = bounds
        return float(np.hypot(x1 - x0, y1 - y0) + 2 * np.pi * self.turning_radius)

    def curve(self, a, b):
        from .curves import Curve
        return Curve(self.steering, a, b, self.turning_radius)

    def dense(self, Q, step: float, dtheta: float = np.radians(3.0)) -> np.ndarray:
        """Poses along the path through the states Q, following the curves: at most `step` of
        arc and `dtheta` of heading apart, every segment end (cusps included) sampled."""
        Q = np.asarray(Q, float)
        out = [Q[:1]]
        for a, b in zip(Q[:-1], Q[1:]):
            S = self.curve(a, b).sample(step, dtheta)[1:]
            S[-1] = b  # each curve ends on its state exactly: no rounding step backward at a junction
            out.append(S)
        return np.vstack(out)

    def directions(self, Q) -> list[tuple[float, float]]:
        """[(signed length, ...)] of every curve segment along the path through Q, in order
        (negative: reverse)."""
        Q = np.asarray(Q, float)
        return [v for a, b in zip(Q[:-1], Q[1:]) for _, v in self.curve(a, b).segments if v != 0.0]

    def cusps(self, Q) -> int:
        """Changes of driving direction along the path through the states Q."""
        s = np.sign(self.directions(Q))
        return int(np.count_nonzero(s[1:] != s[:-1])) if len(s) else 0

    def describe(self):
        out = {**super().describe(), "steering": self.steering, "turning_radius": self.turning_radius}
        if self.limits is not None:
            from dataclasses import asdict
            out["limits"] = {k: v for k, v in asdict(self.limits).items() if v is not None}
        return out
