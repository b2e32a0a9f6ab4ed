"""Forward-only Dubins lower bounds for reaching a disc with free final heading.

With free terminal heading the shortest forward path to a point outside the turning circles
is "turn, then straight" (CS): turn on the left or right circle of radius R until the heading
points at the target, then drive straight.  The shortest path into a disc is the least CS
length over the disc's boundary points (or zero when the start is already inside).  Used as
the obstacle-free lower bound against which lattice paths are measured.
"""
from __future__ import annotations

import math

import numpy as np


def cs_lengths(pose, P: np.ndarray, R: float, sides=(1.0, -1.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For target points P (m, 2): (length, side, turn) of the shortest CS path from pose, where
    side is +1 (left) or -1 (right) and turn the arc angle (rad).  inf where neither circle
    admits a CS path (the point is inside both turning circles)."""
    x, y, th = (float(v) for v in pose)
    P = np.atleast_2d(np.asarray(P, float))
    best = np.full(len(P), np.inf); side = np.zeros(len(P)); turn = np.zeros(len(P))
    for s in sides:
        cx, cy = x - s * R * math.sin(th), y + s * R * math.cos(th)  # circle centre
        dx, dy = P[:, 0] - cx, P[:, 1] - cy
        dc = np.hypot(dx, dy)
        ok = dc >= R
        t = np.sqrt(np.maximum(dc ** 2 - R ** 2, 0.0))  # tangent length
        # the tangent point's angle on the circle, seen from the centre
        a_t = np.arctan2(dy, dx) - s * np.arccos(np.clip(R / np.where(ok, dc, 1.0), -1, 1))
        a_0 = math.atan2(y - cy, x - cx)
        phi = (s * (a_t - a_0)) % (2 * math.pi)
        phi = np.where(phi > 2 * math.pi - 1e-9, 0.0, phi)  # rounding: "no turn" read as a full turn
        L = np.where(ok, R * phi + t, np.inf)
        better = L < best
        best = np.where(better, L, best); side = np.where(better, s, side); turn = np.where(better, phi, turn)
    return best, side, turn


def shortest_to_disc(pose, center, tol: float, R: float, samples: int = 720,
                     sides=(1.0, -1.0)) -> tuple[float, float, float, float]:
    """(length, side, turn, straight) of the shortest forward CS path from pose into the disc
    (center, tol); length 0 if the pose is already inside; inf if no CS path exists."""
    cx, cy = float(center[0]), float(center[1])
    if math.hypot(pose[0] - cx, pose[1] - cy) <= tol:
        return 0.0, 0.0, 0.0, 0.0
    a = np.linspace(-math.pi, math.pi, samples, endpoint=False)
    P = np.c_[cx + tol * np.cos(a), cy + tol * np.sin(a)]
    L, S, T = cs_lengths(pose, P, R, sides)
    i = int(np.argmin(L))
    return float(L[i]), float(S[i]), float(T[i]), float(L[i] - R * T[i])


def cs_to_point(x: float, y: float, th: float, px: float, py: float, R: float, sides=(1.0, -1.0)) -> float:
    """Scalar length of the shortest CS path from (x, y, th) to the point (px, py); inf if none."""
    best = math.inf
    for s in sides:
        cx, cy = x - s * R * math.sin(th), y + s * R * math.cos(th)
        dx, dy = px - cx, py - cy
        dc = math.hypot(dx, dy)
        if dc < R:
            continue
        a_t = math.atan2(dy, dx) - s * math.acos(min(1.0, R / dc))
        phi = (s * (a_t - math.atan2(y - cy, x - cx))) % (2 * math.pi)
        if phi > 2 * math.pi - 1e-9:
            phi = 0.0
        best = min(best, R * phi + math.sqrt(max(dc * dc - R * R, 0.0)))
    return best
