"""The checkers' warm-up units: each calls one robot kind's batch or single-state kernels once,
on a tiny problem (a module outside `validity`, which never imports the scene module)."""
from __future__ import annotations

import numpy as np

from ..scenario.scene import Scene
from ..spaces import Arm, Car, CarLike, Needle
from ..validity.batch import BatchChecker
from ..validity.state import StateChecker
from .compiled import on_warm_up


def tiny_problem(kind: str):
    """A robot of `kind` and a small scene with one triangle: what the warm-ups call kernels on."""
    scene = Scene.build(((0, 10), (0, 10)), [[(4, 4), (6, 4), (5, 6)]])
    robots = {"arm": lambda: [Arm([3.0, 3.0], base=(1.0, 1.0))], "car": lambda: [Car(1.0, 0.5)],
              "carlike": lambda: [CarLike(1.0, 0.5, "dubins", 1.0), CarLike(1.0, 0.5, "reeds-shepp", 1.0)],
              "needle": lambda: [Needle(1.0, 0.5, 1.0, 1.0, [-0.5, 0.0, 0.5])]}
    q = np.array([0.1, 0.2]) if kind == "arm" else np.array([2.0, 2.0, 0.3])
    return scene, robots[kind](), q


@on_warm_up("state-checker", ("arm", "car", "carlike", "needle"))
def _warm_up(kind: str) -> None:
    scene, robots, q = tiny_problem(kind)
    for robot in robots:
        chk = StateChecker(robot, scene)
        b = q + 0.05
        chk.is_valid(q)
        chk.clearance(q)
        chk.motion_valid(q, b)
        if kind == "carlike":
            chk.car_arc(q, 1.0, 0.3, -1.0)
        if kind == "needle":
            chk.arc_valid(q, 0.5, 0.5)
            chk.propagate(q, 0.5, 0.5)


@on_warm_up("batch-checker", ("arm", "car", "carlike", "needle"))
def _warm_up(kind: str) -> None:
    scene, robots, q = tiny_problem(kind)
    b = q + 0.05
    for robot in robots:
        batch = BatchChecker(robot, scene)
        batch.motions_valid(q[None], b[None])
        batch.clearance(np.vstack([q, b]))
        batch.valid_mask(np.vstack([q, b]))
        if kind == "needle":
            batch.arcs_valid(q[None], 0.5, 0.5)
