"""OMPL's kinematic-chain benchmark (`demos/KinematicChainBenchmark.cpp`) as a planarmp scenario.

An N-link chain of links 1/N from the origin, self-collision on, threads a "horn": two polyline
walls of N - 1 segments each that curl around the start configuration.  As in the demo:
`createHornEnvironment(N, log(N) / N)`, start joints (0, pi/N, ..., pi/N), goal joints
(pi - 0.001, 0, ..., 0).

Two differences from the demo, both stated in the scenario's description: the demo's plane is
unbounded, planarmp's workspace is [-2, 2]^2 (the chain reaches 1, so its joints never come
near the walls); and the demo extends the last link by 0.001 for its checks, planarmp checks
the links as they are.  The demo's contact test ignores touching at segment ends and collinear
overlap; planarmp counts every contact (stricter, never looser).
"""
from __future__ import annotations

import math

import numpy as np

#: the workspace half-width: twice the chain's reach
HALF_WIDTH = 2.0


def horn(links: int) -> tuple[np.ndarray, np.ndarray]:
    """The demo's two horn walls for N links, as point arrays (N, 2): lower, upper."""
    d = links
    eps = math.log(d) / d
    w = 1.0 / d
    walls = []
    for y0, scale in ((-eps, w * (1.0 + math.pi * eps)), (eps, w * (1.0 - math.pi * eps))):
        x, y, theta = w, y0, 0.0
        pts = [(x, y)]
        for _ in range(d - 1):
            theta += math.pi / d
            x, y = x + math.cos(theta) * scale, y + math.sin(theta) * scale
            pts.append((x, y))
        walls.append(np.array(pts))
    return walls[0], walls[1]


def start_goal(links: int) -> tuple[np.ndarray, np.ndarray]:
    """The demo's start and goal joint angles (radians)."""
    start = np.full(links, math.pi / links)
    start[0] = 0.0
    goal = np.zeros(links)
    goal[0] = math.pi - 0.001
    return start, goal


def _pairs(P: np.ndarray) -> str:
    return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in P.tolist()) + "]"


def _angles_deg(q: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(v)) for v in np.degrees(q)) + "]"


def scenario_toml(links: int) -> str:
    """The scenario file (TOML) of OMPL's kinematic-chain problem with `links` links."""
    if isinstance(links, bool) or not isinstance(links, int) or links < 3:
        raise ValueError(f"--links must be an integer >= 3 (the horn needs two segments a wall), got {links!r}")
    lower, upper = horn(links)
    start, goal = start_goal(links)
    h = HALF_WIDTH
    return f'''format = 1
name = "kinematic-chain-{links}"
description = """OMPL's kinematic-chain benchmark (demos/KinematicChainBenchmark.cpp) with {links} links: \
links 1/{links} from the origin, self-collision on, threading the horn createHornEnvironment({links}, \
log({links})/{links}); start and goal as in the demo's main.  Differences: a [-{h:g}, {h:g}]^2 workspace \
(the demo's plane is unbounded; the chain reaches 1), no 0.001 extension of the last link, and every \
contact counts (the demo ignores touching ends and collinear overlap)."""

[workspace]
bounds = [[-{h!r}, {h!r}], [-{h!r}, {h!r}]]

[[obstacle]]
name = "horn, lower wall"
segments = {_pairs(lower)}

[[obstacle]]
name = "horn, upper wall"
segments = {_pairs(upper)}

[robot]
type = "arm"
base = [0.0, 0.0]
link_lengths = [{", ".join([repr(1.0 / links)] * links)}]
self_collision = true

[start]
joints_deg = {_angles_deg(start)}

[[goal]]
joints_deg = {_angles_deg(goal)}
'''
