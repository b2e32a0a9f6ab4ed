"""A rigid planar body of any shape: the outlines a user gives and their exact convex parts.

The compiled checkers test convex polygons; a non-convex outline, or a body of several
(possibly disjoint) outlines, is split once into convex parts whose union is the body exactly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RigidBody:
    """`outlines`: simple CCW polygons (k, 2) in the pose's frame, as given; `parts`: convex CCW
    polygons covering exactly their union (one per convex outline)."""

    outlines: tuple
    parts: tuple

    @classmethod
    def of(cls, outlines) -> RigidBody:
        """The body of simple polygons `outlines` (each a (k, 2) vertex list, either winding).
        Raises ValueError naming the polygon (by index, when there are several) and its defect."""
        from ..scenario.polygons import convex_parts, drop_flat, simple_ccw
        outs, parts = [], []
        many = len(outlines) > 1
        for i, verts in enumerate(outlines):
            try:
                P = drop_flat(simple_ccw(verts))
                parts.extend(convex_parts(P))
            except ValueError as exc:
                raise ValueError(f"polygon {i}: {exc}" if many else str(exc)) from None
            outs.append(P)
        return cls(tuple(outs), tuple(np.ascontiguousarray(p, float) for p in parts))

    @property
    def vertices(self) -> np.ndarray:
        """Every outline vertex (k, 2): the points that bound the body (walls, sweep radius)."""
        return np.vstack(self.outlines)

    @property
    def convex(self) -> bool:
        return len(self.parts) == 1

    def kernel_array(self) -> np.ndarray:
        """The parts as the compiled kernels read them: (k, 3) rows x, y, part index, each part's
        vertices consecutive and CCW."""
        return np.ascontiguousarray(np.vstack([np.c_[p, np.full(len(p), float(i))]
                                               for i, p in enumerate(self.parts)]), float)

    def describe(self) -> dict:
        rows = [P.tolist() for P in self.outlines]
        return {"shape": rows[0]} if len(rows) == 1 else {"shapes": rows}


def kernel_body(robot) -> np.ndarray:
    """The (k, 3) part array of a rigid robot (car or needle) for the compiled kernels."""
    body = getattr(robot, "rigid_body", None)
    if body is not None:
        return body.kernel_array()
    P = np.asarray(robot.local_polygon, float)
    return np.ascontiguousarray(np.c_[P, np.zeros(len(P))], float)
