"""State validity in plain numpy (geometry.py's kernels): no compiled code, so loading and
validating a scenario never compiles or loads a kernel.  The batch checker's `valid_mask` is
the same test compiled; the tests compare the two."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import geometry as geo
from ..spaces.base import Robot

if TYPE_CHECKING:
    from ..scenario.scene import Scene

CHUNK = 4096


class ReferenceChecker:
    """`is_valid` / `valid_mask` of `robot` in `scene`, in numpy."""

    def __init__(self, robot: Robot, scene: Scene, obstacles: geo.ObstacleSet | None = None):
        self.robot, self.scene = robot, scene
        self.obstacles = obstacles if obstacles is not None else geo.ObstacleSet.from_polygons(scene.obstacles)

    def wall_clearance(self, Q: np.ndarray) -> np.ndarray:
        """(m,) the least distance of a bound point inside the workspace walls (< 0: outside)."""
        (x0, x1), (y0, y1) = self.scene.bounds
        P = self.robot.bound_points(Q)
        return np.minimum.reduce([P[..., 0] - x0, x1 - P[..., 0], P[..., 1] - y0, y1 - P[..., 1]]).min(-1)

    def obstacle_hits(self, Q: np.ndarray) -> np.ndarray:
        """(m, k) True where the body at Q[i] touches obstacle part j."""
        if len(self.obstacles) == 0:
            return np.zeros((len(Q), 0), bool)
        if self.robot.body_kind == "segments":
            body = self.robot.body(Q)
            m, n = body.shape[:2]
            hit = geo.segments_intersect_polygons(body[:, :, 0].reshape(-1, 2), body[:, :, 1].reshape(-1, 2),
                                                  self.obstacles)
            return hit.reshape(m, n, -1).any(axis=1)
        parts = self.robot.parts_at(Q) if hasattr(self.robot, "parts_at") else [self.robot.body(Q)]
        return np.logical_or.reduce([geo.polygons_intersect_polygons(P, self.obstacles) for P in parts])

    def self_hits(self, Q: np.ndarray) -> np.ndarray:
        """(m,) True where an arm with self-collision on touches itself (links that are not
        neighbours touch); always False for other robots."""
        if not getattr(self.robot, "self_collision", False):
            return np.zeros(len(Q), bool)
        return geo.chain_self_touch(self.robot.joints(Q))

    def valid_mask(self, Q) -> np.ndarray:
        """(m,) True where the state is inside the bounds, touches no obstacle and (an arm with
        self-collision on) does not touch itself."""
        Q = np.atleast_2d(np.asarray(Q, float))
        out = np.zeros(len(Q), bool)
        for i in range(0, len(Q), CHUNK):
            q = Q[i:i + CHUNK]
            ok = self.wall_clearance(q) >= 0
            idx = np.flatnonzero(ok)
            if len(idx):
                ok[idx] = ~self.obstacle_hits(q[idx]).any(-1) & ~self.self_hits(q[idx])
            out[i:i + CHUNK] = ok
        return out

    def is_valid(self, q) -> bool:
        return bool(self.valid_mask(np.asarray(q, float)[None])[0])
