"""python-fcl validity for one state at a time: the checker OMPL's callbacks use.

Modelling (see fcl-2d notes): obstacles are tall convex prisms (z in [-S, S + 1], identity
pose) in a DynamicAABBTree manager; robot parts are slabs at z in [-0.5, 0.5] with a
different mid-plane (GJK distance is unreliable when the mid-planes coincide).  Arm links are
zero-width boxes (each on its own mid-plane, so that self-collision pairs are reliable too),
segment obstacles zero-width boxes as tall as the prisms, the car a box, the needle a
triangular prism.  Motions are certified by
conservative advancement over FCL distances, exactly like the numpy checker.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import fcl
import numpy as np

from ..spaces import Arm, Car, Needle
from ..spaces.base import Robot

if TYPE_CHECKING:  # scenes hold validity checkers; validity only needs their type
    from ..scenario.scene import Scene


def _prism(poly: np.ndarray, z0: float, z1: float) -> fcl.Convex:
    P = np.asarray(poly, float)  # CCW (scene polygons are normalised)
    n = len(P)
    V = np.vstack([np.c_[P, np.full(n, z0)], np.c_[P, np.full(n, z1)]])
    faces = [n, *range(n - 1, -1, -1), n, *range(n, 2 * n)]
    for i in range(n):
        j = (i + 1) % n
        faces += [4, i, j, j + n, i + n]
    return fcl.Convex(V, n + 2, faces)


def _wall(P: np.ndarray, S: float) -> fcl.CollisionObject:
    """A segment obstacle: a zero-width box as tall as the prisms (exact, like the links)."""
    (ax, ay), (bx, by) = np.asarray(P, float)
    obj = fcl.CollisionObject(fcl.Box(math.hypot(bx - ax, by - ay), 0.0, 2.0 * S + 1.0))
    obj.setQuatRotation(_quat(math.atan2(by - ay, bx - ax)))
    obj.setTranslation(np.array([0.5 * (ax + bx), 0.5 * (ay + by), 0.5]))
    return obj


def _quat(th: float) -> np.ndarray:
    return np.array([math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)])  # (w, x, y, z)


class FclChecker:
    """`is_valid`, `clearance` and certified `motion_valid` for single states, via python-fcl."""

    def __init__(self, robot: Robot, scene: Scene, eps: float | None = None, max_steps: int = 100000):
        self.robot, self.scene = robot, scene
        self.eps = float(eps if eps is not None else 1e-6 * scene.size)
        self.max_steps = max_steps
        S = 2.0 * scene.size + 10.0
        self._objs = [_wall(P, S) if len(P) == 2 else fcl.CollisionObject(_prism(P, -S, S + 1.0))
                      for P in scene.obstacles]
        self.mgr = fcl.DynamicAABBTreeCollisionManager()
        if self._objs:
            self.mgr.registerObjects(self._objs)
        self.mgr.setup()
        #: link pairs that may not touch (an arm with self-collision: links that are not neighbours)
        self._pairs: list[tuple[int, int]] = []
        if isinstance(robot, Arm):
            self.parts = [fcl.CollisionObject(fcl.Box(float(L), 0.0, 1.0)) for L in robot.lengths]
            if robot.self_collision:
                n = robot.dim
                self._pairs = [(i, j) for i in range(n) for j in range(i + 2, n)]
        elif isinstance(robot, Car) and (robot.shape is not None or robot.shapes is not None):
            self.parts = [fcl.CollisionObject(_prism(P, -0.5, 0.5)) for P in robot.rigid_body.parts]
        elif isinstance(robot, Car):
            self.parts = [fcl.CollisionObject(fcl.Box(robot.length, robot.width, 1.0))]
        elif isinstance(robot, Needle):
            self.parts = [fcl.CollisionObject(_prism(robot.local_body, -0.5, 0.5))]
        else:
            raise TypeError(f"no FCL model for {type(robot).__name__}")
        self.creq = fcl.CollisionRequest()
        self.dreq = fcl.DistanceRequest()
        self.state_checks = 0
        self.motion_checks = 0

    # ---- placing the robot -------------------------------------------------------------------
    def _place(self, q) -> list[tuple[float, float]]:
        """Move the robot parts to q; return the points that must lie inside the bounds."""
        r = self.robot
        if isinstance(r, Arm):
            x, y = float(r.base[0]), float(r.base[1])
            a = 0.0
            pts = []
            for obj, L, qi in zip(self.parts, r.lengths, q):
                a += qi
                c, s = math.cos(a), math.sin(a)
                obj.setQuatRotation(_quat(a))
                # each link's slab has its own mid-plane (GJK is unreliable where two coincide)
                obj.setTranslation(np.array([x + 0.5 * L * c, y + 0.5 * L * s, 0.01 * len(pts)]))
                x, y = x + L * c, y + L * s
                pts.append((x, y))
            return pts
        x, y, th = float(q[0]), float(q[1]), float(q[2])
        self.parts[0].setQuatRotation(_quat(th))
        if isinstance(r, Car) and (r.shape is not None or r.shapes is not None):
            c, s = math.cos(th), math.sin(th)
            for obj in self.parts:
                obj.setQuatRotation(_quat(th))
                obj.setTranslation(np.array([x, y, 0.0]))
            return [(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in r.local_corners.tolist()]
        if isinstance(r, Car):
            c, s = math.cos(th), math.sin(th)
            # the box is centred on the rectangle, which lies pose_point behind the pose point
            self.parts[0].setTranslation(np.array([x - r.pose_point * c, y - r.pose_point * s, 0.0]))
            return [(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in r.local_corners.tolist()]
        self.parts[0].setTranslation(np.array([x, y, 0.0]))
        # needle: only the tip must stay inside; a straight tip path between two inside points stays inside
        return [(x, y)]

    def _wall(self, pts) -> float:
        (x0, x1), (y0, y1) = self.scene.bounds
        return min(min(px - x0, x1 - px, py - y0, y1 - py) for px, py in pts)

    def is_valid(self, q) -> bool:
        self.state_checks += 1
        if self._wall(self._place(q)) < 0:
            return False
        if not self._objs and not self._pairs:
            return True
        for obj in self.parts:
            cd = fcl.CollisionData(self.creq)
            self.mgr.collide(obj, cd, fcl.defaultCollisionCallback)
            if cd.result.is_collision:
                return False
        for i, j in self._pairs:
            if fcl.collide(self.parts[i], self.parts[j], self.creq, fcl.CollisionResult()):
                return False
        return True

    def clearance(self, q) -> float:
        """Distance from the body to the nearest obstacle or wall; <= 0 when invalid."""
        self.state_checks += 1
        c = self._wall(self._place(q))
        if not self.robot.walls_in_clearance:
            c = float("inf") if c >= 0 else 0.0
        if c <= 0:
            return c
        for obj in self.parts if self._objs else ():
            dd = fcl.DistanceData(self.dreq)
            self.mgr.distance(obj, dd, fcl.defaultDistanceCallback)
            d = dd.result.min_distance
            if d <= 0:
                return 0.0
            c = min(c, d)
        # a link pair at distance d: each link moving less than d / 2 keeps them apart, so the
        # cover (one sweep bound for every body point) reads it as clearance d / 2
        for i, j in self._pairs:
            d = fcl.distance(self.parts[i], self.parts[j], self.dreq, fcl.DistanceResult())
            if d <= 0:
                return 0.0
            c = min(c, 0.5 * d)
        return c

    def motion_valid(self, a, b) -> bool:
        """Certified straight motion a -> b (shortest way round for angles); see `cover`."""
        self.motion_checks += 1
        r = self.robot
        a, b = np.asarray(a, float), np.asarray(b, float)
        M = float(r.sweep_bound(a[None], b[None])[0])
        if getattr(r, "curve_kind", None) is not None:  # a car-like car: along its curve
            return self.cover(lambda t: r.interpolate(a, b, t), M, self.clearance(a), self.clearance(b))
        D = r.difference(a, b)
        return self.cover(lambda t: r.normalize(a + t * D), M, self.clearance(a), self.clearance(b))

    def cover(self, state_at, M: float, ca: float, cb: float) -> bool:
        """Certify a motion given `state_at(t)` for t in [0, 1], a bound M on how far any body
        point travels over the whole motion, and the end clearances ca, cb: bisection cover.

        A state with clearance c certifies the part within (c - eps) / M of it.  Gaps are
        processed breadth-first (midpoints first), which finds collisions quickly instead of
        creeping toward a contact as plain marching does.
        """
        if ca <= self.eps or cb <= self.eps:
            return False
        if M == 0.0:
            return True
        gaps = [((ca - self.eps) / M, 1.0 - (cb - self.eps) / M)]
        evals = 0
        while gaps:
            nxt = []
            for lo, hi in gaps:
                if lo >= hi:
                    continue
                t = 0.5 * (lo + hi)
                c = self.clearance(state_at(t))
                evals += 1
                if c <= self.eps or evals > self.max_steps:
                    return False
                w = (c - self.eps) / M
                nxt.append((lo, t - w))
                nxt.append((t + w, hi))
            gaps = nxt
        return True
