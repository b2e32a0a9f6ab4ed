"""How long a car-like path takes to drive, estimated in microseconds rather than profiled: what a
planner can lower while it still changes the path (`planners.shortcut.time_shortcut`).

A path's curves are cut into stretches driven in one direction; each stretch is driven from rest
to rest at the bounds |v| <= the direction's speed and |dv/dt| <= accel (the time-optimal
bang-bang drive of its length), and every change of steering where two pieces meet (a cusp, or a
jump between arcs and lines) costs |d steer| / steer_rate.  It lies between the time-optimal
drive under |v| and |a| alone (stopping at cusps only) and the stop-and-steer drive (which also
stops at every jump within a stretch), and ranks paths the way their trajectories rank: a cusp
costs a stop, a start and a turn of the wheels, several seconds, against a fraction of a second
for a metre of path.
"""
from __future__ import annotations

import math

import numpy as np


def pieces(curve) -> np.ndarray:
    """(m, 3) rows [length (m), direction +-1, curvature (1/m)] of a curve's segments in order; an
    arc's heading turns left (L) or right (R) when driven forward, the other way in reverse, so
    its curvature (heading change per travelled metre) is +-1/R times the direction."""
    rows = []
    for kind, v in curve.segments:
        d = 1.0 if v > 0 else -1.0
        kappa = 0.0 if kind == "S" else (1.0 if kind == "L" else -1.0) * d / curve.R
        rows.append((abs(v), d, kappa))
    return np.array(rows, float).reshape(-1, 3)


def stretch_time(length: float, speed: float, accel: float) -> float:
    """The shortest time to drive `length` from rest to rest at |v| <= speed, |a| <= accel."""
    if length <= 0.0:
        return 0.0
    if length >= speed * speed / accel:
        return length / speed + speed / accel
    return 2.0 * math.sqrt(length / accel)


def pieces_time(P: np.ndarray, lim) -> float:
    """The estimated drive time [s] of pieces P (`pieces` rows, in driving order) under `lim`."""
    if not len(P):
        return 0.0
    steer = np.arctan(lim.wheelbase * P[:, 1] * P[:, 2])
    t = float(np.abs(np.diff(steer)).sum()) / lim.steer_rate
    cut = np.flatnonzero(np.diff(P[:, 1]) != 0) + 1
    for part in np.split(np.arange(len(P)), cut):
        speed = lim.speed if P[part[0], 1] > 0 else lim.reverse
        t += stretch_time(float(P[part, 0].sum()), speed, lim.accel)
    return t


def drive_time(robot, Q) -> float:
    """The estimated drive time [s] of the path through states Q (k, 3) of a car-like car with
    drive limits."""
    Q = np.asarray(Q, float)
    return pieces_time(np.vstack([pieces(robot.curve(a, b)) for a, b in zip(Q[:-1], Q[1:])] or [np.empty((0, 3))]),
                       robot.limits)
